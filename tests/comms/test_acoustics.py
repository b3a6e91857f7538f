"""Oracle values of the acoustics formulas: absorption, sound speed, noise, BER."""

import math

import numpy as np
import pytest

from cslam_sim.comms import acoustics as ac


def test_thorp_absorption_matches_published_values():
    assert ac.thorp_db_per_km(10.0) == pytest.approx(1.187, abs=5e-4)
    assert ac.thorp_db_per_km(25.0) == pytest.approx(6.105, abs=5e-4)


def test_francois_garrison_at_10khz_10c_s35_1000m_ph81():
    assert ac.francois_garrison_db_per_km(10.0, 10.0, 35.0, 1000.0, 8.1) == pytest.approx(0.868, abs=5e-4)


def test_francois_garrison_grows_with_frequency_and_falls_with_depth():
    fg = ac.francois_garrison_db_per_km
    assert fg(20.0, 10, 35, 100, 8) > fg(10.0, 10, 35, 100, 8) > fg(5.0, 10, 35, 100, 8)
    assert fg(10.0, 10, 35, 3000, 8) < fg(10.0, 10, 35, 0, 8)


def test_mackenzie_sound_speed():
    assert ac.mackenzie_sound_speed_mps(10.0, 35.0, 1000.0) == pytest.approx(1506.26, abs=5e-3)
    # Warmer water is faster.
    assert ac.mackenzie_sound_speed_mps(20.0, 35.0, 10.0) > ac.mackenzie_sound_speed_mps(5.0, 35.0, 10.0)


def test_coates_noise_psd():
    assert ac.noise_psd_db(10.0, 0.5, 0.0) == pytest.approx(29.35, abs=5e-3)
    # More wind and more shipping make more noise.
    assert ac.noise_psd_db(10.0, 0.5, 10.0) > ac.noise_psd_db(10.0, 0.5, 0.0)
    assert ac.noise_psd_db(0.1, 1.0, 0.0) > ac.noise_psd_db(0.1, 0.0, 0.0)


def test_bpsk_awgn_ber_at_10db():
    assert ac.bit_error_rate("bpsk", "awgn", 10.0) == pytest.approx(3.87e-6, rel=5e-3)


def test_rician_k0_equals_rayleigh_and_large_k_tends_to_awgn():
    for mod in ("bpsk", "bfsk"):
        for ebn0_db in (0.0, 10.0, 20.0):
            g = 10 ** (ebn0_db / 10)
            assert ac.ber_rician(mod, g, 0.0) == pytest.approx(ac.ber_rayleigh(mod, g), rel=2e-3)
    assert ac.ber_rician("bpsk", 10.0, 1e4) == pytest.approx(float(ac.ber_awgn("bpsk", 10.0)), rel=0.05)


def test_bfsk_noncoherent_awgn_closed_form_and_fading_hurts():
    assert ac.bit_error_rate("bfsk", "awgn", 10.0) == pytest.approx(0.5 * math.exp(-5.0))
    assert ac.bit_error_rate("bpsk", "rayleigh", 10.0) > ac.bit_error_rate("bpsk", "awgn", 10.0)


def test_per_formula_and_transmission_loss():
    ber = 1e-4
    assert ac.packet_error_rate(ber, 4096) == pytest.approx(1 - (1 - ber) ** 4096)
    assert ac.packet_error_rate(0.0, 100) == 0.0
    tl = ac.transmission_loss_db(7000.0, 1.5, ac.thorp_db_per_km(10.0))
    assert tl == pytest.approx(15 * math.log10(7000.0) + 7.0 * 1.187, abs=0.01)
    assert np.all(np.diff([ac.transmission_loss_db(r, 1.5, 1.0) for r in (10, 100, 1000, 1e4)]) > 0)
