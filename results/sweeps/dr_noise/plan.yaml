- run_id: 209cb247f1616ec5
  variant: png
  seed: 1
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 6dc4cf204790e4c7
  variant: png
  seed: 2
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 163e8238d75d6edc
  variant: png
  seed: 3
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 05f0edffe0568ef0
  variant: png
  seed: 4
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 5d1c51bade768520
  variant: png
  seed: 5
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 3c0a996de7fdb353
  variant: png
  seed: 1
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 4745ba56f25b6040
  variant: png
  seed: 2
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 2bd2fcacd7ed73cb
  variant: png
  seed: 3
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: b422e8e1c9c13c5d
  variant: png
  seed: 4
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: fefa788f57d6e74f
  variant: png
  seed: 5
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: f4781dd9e4c6ea4b
  variant: png
  seed: 1
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 94b1c3661deb5d8f
  variant: png
  seed: 2
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: d04d0cfff9bcbef8
  variant: png
  seed: 3
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 176c3ede9ed84c90
  variant: png
  seed: 4
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 0cfdfbbcfa3b6d27
  variant: png
  seed: 5
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 424d0352a1691091
  variant: png
  seed: 1
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 750a5ce9343577ae
  variant: png
  seed: 2
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: e8faafa97057e5b3
  variant: png
  seed: 3
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 3be8732ef37f2b3f
  variant: png
  seed: 4
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: d52b2b07cf9899b4
  variant: png
  seed: 5
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 88d9e8175bef0a86
  variant: png
  seed: 1
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 9288868f06f898cb
  variant: png
  seed: 2
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: cdc165fe470cb255
  variant: png
  seed: 3
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 988d437c1bd7834d
  variant: png
  seed: 4
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 37da5ccbf45164cc
  variant: png
  seed: 5
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 5bd3f0d541286e7e
  variant: ido
  seed: 1
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 964ca9094e6c4535
  variant: ido
  seed: 2
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 8e4a594975c9f46e
  variant: ido
  seed: 3
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: e2006510110715bb
  variant: ido
  seed: 4
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 96d80dbd6bbcf872
  variant: ido
  seed: 5
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 2ebfcdf4892a5bf2
  variant: ido
  seed: 1
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 608a374b459ff9f4
  variant: ido
  seed: 2
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 82c2587b6544d5f1
  variant: ido
  seed: 3
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 9ee2ee22ccf59ad8
  variant: ido
  seed: 4
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: d598b6b5079cc6fa
  variant: ido
  seed: 5
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 62a0a9313b6770b1
  variant: ido
  seed: 1
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: cd16ffce8883eab1
  variant: ido
  seed: 2
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: bed9931ce0429e25
  variant: ido
  seed: 3
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: f61877ab4a720688
  variant: ido
  seed: 4
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 5ce51f572aae9665
  variant: ido
  seed: 5
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 9397aed58b13f0c0
  variant: ido
  seed: 1
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: f207481eec833d37
  variant: ido
  seed: 2
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: a4ca1c4ef48549f7
  variant: ido
  seed: 3
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: d3603732333398b2
  variant: ido
  seed: 4
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: b9d56bb2b9d8f51c
  variant: ido
  seed: 5
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 898a9370cfb9b4cf
  variant: ido
  seed: 1
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: cce862bfabbf788d
  variant: ido
  seed: 2
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 9e1ed303d294f42c
  variant: ido
  seed: 3
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: e1941b300e631095
  variant: ido
  seed: 4
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: e5f9d3edd8649ecc
  variant: ido
  seed: 5
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: c75b8f7183a90a60
  variant: id
  seed: 1
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 82c788cbb8ab66cd
  variant: id
  seed: 2
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: f0e14c7e521766bc
  variant: id
  seed: 3
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 5998592b3b063884
  variant: id
  seed: 4
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: c44615655c778ae1
  variant: id
  seed: 5
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 35f6ea5743b33ff7
  variant: id
  seed: 1
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 7ae4085ecb9f2645
  variant: id
  seed: 2
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: f79f593d76f0af32
  variant: id
  seed: 3
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 5c374b60d1a99248
  variant: id
  seed: 4
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 63703c4c2864faa4
  variant: id
  seed: 5
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: fd974b0a2560108d
  variant: id
  seed: 1
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 8b3782a1749ee99c
  variant: id
  seed: 2
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: ba458d242d6a8c7f
  variant: id
  seed: 3
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: c578930294626bfe
  variant: id
  seed: 4
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: ce28e9a09ecd48c3
  variant: id
  seed: 5
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 8bdf461e1689614d
  variant: id
  seed: 1
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 3fbc9e9f29279415
  variant: id
  seed: 2
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 060f8b2be0529e55
  variant: id
  seed: 3
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 9bfd7d4d9a17cf5a
  variant: id
  seed: 4
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: e4c010b49b71b470
  variant: id
  seed: 5
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 543a50a712a7cd5f
  variant: id
  seed: 1
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 359d554c4cdc265c
  variant: id
  seed: 2
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 25404d6cd00444d0
  variant: id
  seed: 3
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 5948261e74f897fa
  variant: id
  seed: 4
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 10c482ffee65c9f4
  variant: id
  seed: 5
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: c664a7111a287147
  variant: pca-f
  seed: 1
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: a2ddc8d76342ac5c
  variant: pca-f
  seed: 2
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 501e1bb6d81fee40
  variant: pca-f
  seed: 3
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 2e7da6c5f39f8fa7
  variant: pca-f
  seed: 4
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: a01daaf67e2fa434
  variant: pca-f
  seed: 5
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 60f0f37c3a693506
  variant: pca-f
  seed: 1
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 283f908ac1de59a7
  variant: pca-f
  seed: 2
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: d21101a3ed8d94b9
  variant: pca-f
  seed: 3
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: cc5b59953c10aa7a
  variant: pca-f
  seed: 4
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: d50281446999d886
  variant: pca-f
  seed: 5
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 865f80ca7b2e21f1
  variant: pca-f
  seed: 1
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 59edd00ce8ae4afc
  variant: pca-f
  seed: 2
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 9247981e41d7d39c
  variant: pca-f
  seed: 3
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 03d56527a0f628ed
  variant: pca-f
  seed: 4
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: e95700611705a67b
  variant: pca-f
  seed: 5
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 92abb5ad84e2ebe4
  variant: pca-f
  seed: 1
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 65b443b67490b4c5
  variant: pca-f
  seed: 2
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: d16ea82c3bc10c08
  variant: pca-f
  seed: 3
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 50aff45f50812a88
  variant: pca-f
  seed: 4
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: cca278e86e5e1652
  variant: pca-f
  seed: 5
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 51954e80a7c49727
  variant: pca-f
  seed: 1
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 750283ec3fc28dec
  variant: pca-f
  seed: 2
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 0bae7c92f98c0fcb
  variant: pca-f
  seed: 3
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 3ec7b03b4941c0cd
  variant: pca-f
  seed: 4
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: c14e77653a99159e
  variant: pca-f
  seed: 5
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: a511f0da2f095147
  variant: pca-s
  seed: 1
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: a7d9d98b4efb4e0e
  variant: pca-s
  seed: 2
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 95a71d3302203c0f
  variant: pca-s
  seed: 3
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 1c84e46be32e736b
  variant: pca-s
  seed: 4
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: b0a6292f38ee74d1
  variant: pca-s
  seed: 5
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: a2227111fb6d7a34
  variant: pca-s
  seed: 1
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: ed1aa9955daeca73
  variant: pca-s
  seed: 2
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 8571b7cab994970e
  variant: pca-s
  seed: 3
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: dbca21bb7a625241
  variant: pca-s
  seed: 4
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 660e051d99cbaba5
  variant: pca-s
  seed: 5
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: e958367b75a8d9c6
  variant: pca-s
  seed: 1
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: f7057277e6144894
  variant: pca-s
  seed: 2
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 30af018749256224
  variant: pca-s
  seed: 3
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: dd032a4d1c72721f
  variant: pca-s
  seed: 4
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 6f2b5147d53bf229
  variant: pca-s
  seed: 5
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: f34ccaabb5d2e115
  variant: pca-s
  seed: 1
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 0cb3966c6de7345a
  variant: pca-s
  seed: 2
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: a2fc436d0e19f666
  variant: pca-s
  seed: 3
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 184de2fc27311865
  variant: pca-s
  seed: 4
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 5bdedfb3a5dce365
  variant: pca-s
  seed: 5
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 0bbc58cc1cfead93
  variant: pca-s
  seed: 1
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 18791f614adbb750
  variant: pca-s
  seed: 2
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 4f680962efdf1906
  variant: pca-s
  seed: 3
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: ca5656f5d3f2372d
  variant: pca-s
  seed: 4
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 4dce353ef66a6f26
  variant: pca-s
  seed: 5
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 0af097a9712e4975
  variant: sgp
  seed: 1
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: c246661269defc96
  variant: sgp
  seed: 2
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: c4ea13f972b5939b
  variant: sgp
  seed: 3
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 719746e9f85d40f1
  variant: sgp
  seed: 4
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: cc0b555ea97dd4fb
  variant: sgp
  seed: 5
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 20d601f64aea47fc
  variant: sgp
  seed: 1
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: ab1c2ef0bd82b52c
  variant: sgp
  seed: 2
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: ecb4ae8e6d00a7c2
  variant: sgp
  seed: 3
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 56877c56bf9dbf03
  variant: sgp
  seed: 4
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 0e57433c19c9ebb9
  variant: sgp
  seed: 5
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: def609b54bffb185
  variant: sgp
  seed: 1
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 848a4ffd3a63ab2a
  variant: sgp
  seed: 2
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 2fc14f6e1ad54614
  variant: sgp
  seed: 3
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: b0fc6431cb477f3c
  variant: sgp
  seed: 4
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 756e674dc172dcb2
  variant: sgp
  seed: 5
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 7b7d7646bce9eadf
  variant: sgp
  seed: 1
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 8b130d2d135d687e
  variant: sgp
  seed: 2
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 368f6dd5500cdc8e
  variant: sgp
  seed: 3
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 3f563824dfb47ce5
  variant: sgp
  seed: 4
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 8c4df0cdfb20052c
  variant: sgp
  seed: 5
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: da18e0af8bbe5b92
  variant: sgp
  seed: 1
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 99a5b4950c55e7fa
  variant: sgp
  seed: 2
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: a1e411c93ff51f38
  variant: sgp
  seed: 3
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 656e7611bf553420
  variant: sgp
  seed: 4
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: fe768d5403fc99e2
  variant: sgp
  seed: 5
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
