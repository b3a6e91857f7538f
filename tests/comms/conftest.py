"""Helpers shared by the comms tests: the two-node geometry of the SNR checks and the
source level that gives a wanted Eb/N0 at range."""

import math

from cslam_sim.comms import acoustics as ac

PAPER = {"a": (0.0, 0.0, -500.0), "b": (7000.0, 0.0, -500.0)}


def _sl_for_ebn0(ebn0_db, range_m=7000.0, bw=4000.0, rate=200.0):
    """Source level giving Eb/N0 at range (Thorp, k = 1.5, Coates shipping 0.5, wind 0)."""
    tl = ac.transmission_loss_db(range_m, 1.5, ac.thorp_db_per_km(10.0))
    nl = ac.noise_psd_db(10.0, 0.5, 0.0) + 10 * math.log10(bw)
    return ebn0_db - 10 * math.log10(bw / rate) + tl + nl
