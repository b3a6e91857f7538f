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
- run_id: 5fe2b45d91341400
  variant: png
  seed: 1
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 70c3a528878e969c
  variant: png
  seed: 2
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 194de63d05d0995c
  variant: png
  seed: 3
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: d90b754908455b56
  variant: png
  seed: 4
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 0497793f90a83f1e
  variant: png
  seed: 5
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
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
- run_id: 598e321646cd2f14
  variant: png
  seed: 1
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: a64a6644ee727f12
  variant: png
  seed: 2
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 2b383444dbb6937b
  variant: png
  seed: 3
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 8d91408e1ffe7b87
  variant: png
  seed: 4
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 1c9fe2d0a1fb2665
  variant: png
  seed: 5
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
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
- run_id: bc05ff1e64e30087
  variant: png
  seed: 1
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 2de8d66c483f4930
  variant: png
  seed: 2
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: fcb10f2c230b5c59
  variant: png
  seed: 3
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: e4ac27e5dcb28ab7
  variant: png
  seed: 4
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: d6896280491c5c2c
  variant: png
  seed: 5
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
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
- run_id: c28e6971c2a237e6
  variant: png
  seed: 1
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 3957d691e5a10bda
  variant: png
  seed: 2
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 872ec013c7d0cd00
  variant: png
  seed: 3
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 842068b0beeee377
  variant: png
  seed: 4
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 49ef8d360cb88dc4
  variant: png
  seed: 5
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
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
- run_id: 2e22ccd1c41e66cd
  variant: png
  seed: 1
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: aba389b7be22f9f1
  variant: png
  seed: 2
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 77fd3a2df279eedc
  variant: png
  seed: 3
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: e66907a8dca43edc
  variant: png
  seed: 4
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 74c941fb3427fb8a
  variant: png
  seed: 5
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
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
- run_id: c98f0bd8fa871b68
  variant: ido
  seed: 1
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 141e6fd59dc06a5a
  variant: ido
  seed: 2
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 7e7115abe003535b
  variant: ido
  seed: 3
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 0cb6c05395fc8027
  variant: ido
  seed: 4
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 11acc2e7c18d12b5
  variant: ido
  seed: 5
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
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
- run_id: 81dbbee40b86f40e
  variant: ido
  seed: 1
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 7840c64cb67b8a83
  variant: ido
  seed: 2
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: f3a9bcecb2750670
  variant: ido
  seed: 3
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 64b18da70447d500
  variant: ido
  seed: 4
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 69c05f9bfe174006
  variant: ido
  seed: 5
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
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
- run_id: 8f57a28ba9354e6b
  variant: ido
  seed: 1
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 6fd0dc5627d33530
  variant: ido
  seed: 2
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 58bbe3d50a9c86af
  variant: ido
  seed: 3
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 7c7f6705108b39b4
  variant: ido
  seed: 4
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 18243e2cce83e457
  variant: ido
  seed: 5
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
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
- run_id: 23e2b1b77049ee5d
  variant: ido
  seed: 1
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 6a30467103ecae18
  variant: ido
  seed: 2
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: a11ca88a269ad2a9
  variant: ido
  seed: 3
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: b5b52524a7f14fab
  variant: ido
  seed: 4
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 6aaff926370b52ef
  variant: ido
  seed: 5
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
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
- run_id: b1c0c3217ebfa317
  variant: ido
  seed: 1
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 2b360c8070f077aa
  variant: ido
  seed: 2
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 8cc64f0a70b739cf
  variant: ido
  seed: 3
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: cb18906bbf45867c
  variant: ido
  seed: 4
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: a7fd45f8ffe284f6
  variant: ido
  seed: 5
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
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
- run_id: f8f2aa621c47ed53
  variant: id
  seed: 1
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 91baeffd29261052
  variant: id
  seed: 2
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 471d2d7e747dc597
  variant: id
  seed: 3
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 586e305bb04bae6b
  variant: id
  seed: 4
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 49a3b8a7bb0d8ccc
  variant: id
  seed: 5
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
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
- run_id: 5ddd96252af1b322
  variant: id
  seed: 1
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 58ed058c556ca63c
  variant: id
  seed: 2
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 86cf9fa43f5d2b8c
  variant: id
  seed: 3
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: b0e0c4b00548ab0e
  variant: id
  seed: 4
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: d698194958b6a695
  variant: id
  seed: 5
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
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
- run_id: 97411c9668ccaf6b
  variant: id
  seed: 1
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 890678fe83885488
  variant: id
  seed: 2
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 1d121c39818f6215
  variant: id
  seed: 3
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: f8b576dfe0140a3e
  variant: id
  seed: 4
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: afe0b92810ff01ee
  variant: id
  seed: 5
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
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
- run_id: 71c604d375743e69
  variant: id
  seed: 1
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: e78809e3415182e1
  variant: id
  seed: 2
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 2ff999d5c6010bf0
  variant: id
  seed: 3
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: ca6a524257fd3220
  variant: id
  seed: 4
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 8d320350a47e40eb
  variant: id
  seed: 5
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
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
- run_id: de49aab7b45b19b4
  variant: id
  seed: 1
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 45f387fc00fbce3a
  variant: id
  seed: 2
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: fcdb526010249c6d
  variant: id
  seed: 3
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 8556509ddb665e9c
  variant: id
  seed: 4
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 1a094f6fd7ed7899
  variant: id
  seed: 5
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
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
- run_id: 67f57d0771dae0e8
  variant: pca-f
  seed: 1
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: bbe298a88ea7955b
  variant: pca-f
  seed: 2
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: c2c117348721d1e8
  variant: pca-f
  seed: 3
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: ea06f6f61fafb098
  variant: pca-f
  seed: 4
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 894c11204cff067b
  variant: pca-f
  seed: 5
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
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
- run_id: eb435dbe6813bbc0
  variant: pca-f
  seed: 1
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: bf6a38bcb74a811c
  variant: pca-f
  seed: 2
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 0f8164d0c2417265
  variant: pca-f
  seed: 3
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: d79bf77efe62aa11
  variant: pca-f
  seed: 4
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: d55b5c645b7e6776
  variant: pca-f
  seed: 5
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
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
- run_id: efc6455606a77df5
  variant: pca-f
  seed: 1
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: ede6787090cdfbbc
  variant: pca-f
  seed: 2
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: fb463f035a22dbd2
  variant: pca-f
  seed: 3
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 9393d95187783c5e
  variant: pca-f
  seed: 4
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 392215b7f1e77aa4
  variant: pca-f
  seed: 5
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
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
- run_id: b53c14f69ec6e47a
  variant: pca-f
  seed: 1
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 042bb67dbb77fc3f
  variant: pca-f
  seed: 2
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 2f13defd0df4582f
  variant: pca-f
  seed: 3
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 9dcd495c57715029
  variant: pca-f
  seed: 4
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 8f2eccb88e32b9ae
  variant: pca-f
  seed: 5
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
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
- run_id: 8c9dd8c1727730ba
  variant: pca-f
  seed: 1
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 5d19b09b4f1951fa
  variant: pca-f
  seed: 2
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 34fe1ff50ee5883a
  variant: pca-f
  seed: 3
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 999e18744093cecc
  variant: pca-f
  seed: 4
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: f798201a4491e32d
  variant: pca-f
  seed: 5
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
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
- run_id: c69d0c413d4ce0e1
  variant: pca-s
  seed: 1
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: ee2fb6b5268796cd
  variant: pca-s
  seed: 2
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: bf3303505842ae06
  variant: pca-s
  seed: 3
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 43f4f84b230f3d5b
  variant: pca-s
  seed: 4
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 52e38f219c1fac5a
  variant: pca-s
  seed: 5
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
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
- run_id: 9bffa505fbd82ebd
  variant: pca-s
  seed: 1
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 0995226b3e9d555a
  variant: pca-s
  seed: 2
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: dc92a96d67a681b6
  variant: pca-s
  seed: 3
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 06401d3e62ab1b61
  variant: pca-s
  seed: 4
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: be8aa38c5cd659b6
  variant: pca-s
  seed: 5
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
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
- run_id: 38b486206c8c45b2
  variant: pca-s
  seed: 1
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 9f93b1bfba3ea5d7
  variant: pca-s
  seed: 2
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: ae0e25ddc8824610
  variant: pca-s
  seed: 3
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 6313062860f4d0ce
  variant: pca-s
  seed: 4
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 751f5ef1d66a88b8
  variant: pca-s
  seed: 5
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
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
- run_id: 057415817f9a4e29
  variant: pca-s
  seed: 1
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: bc7a079f4557e1ae
  variant: pca-s
  seed: 2
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 8ae6c158bb61ab04
  variant: pca-s
  seed: 3
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 6f49406c586610f4
  variant: pca-s
  seed: 4
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: b887c46940021714
  variant: pca-s
  seed: 5
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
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
- run_id: 727b4a9f5d420f75
  variant: pca-s
  seed: 1
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: fe9e4026569ce518
  variant: pca-s
  seed: 2
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 1e18925f3c4aae22
  variant: pca-s
  seed: 3
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 4b9e20709681765f
  variant: pca-s
  seed: 4
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 029a969b119ed00a
  variant: pca-s
  seed: 5
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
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
- run_id: d73efefe45d358ab
  variant: sgp
  seed: 1
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: a26880178dc3a558
  variant: sgp
  seed: 2
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 62f09c34bb7efe20
  variant: sgp
  seed: 3
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 9d2480d5d28aaf46
  variant: sgp
  seed: 4
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 94618d01326d746e
  variant: sgp
  seed: 5
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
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
- run_id: 73330c8a20ee0143
  variant: sgp
  seed: 1
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 2b39fbb7f3ab9ec4
  variant: sgp
  seed: 2
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: fa046c3aa290529f
  variant: sgp
  seed: 3
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 644c53cece696d84
  variant: sgp
  seed: 4
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 0b533998ffb600a1
  variant: sgp
  seed: 5
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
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
- run_id: b933605ed586c74d
  variant: sgp
  seed: 1
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 4bf1288448f70194
  variant: sgp
  seed: 2
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 54f7488ad6c68efe
  variant: sgp
  seed: 3
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 3de6040b426e9dbe
  variant: sgp
  seed: 4
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 1af6bd0d82be797d
  variant: sgp
  seed: 5
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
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
- run_id: b12b7634eb22551f
  variant: sgp
  seed: 1
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 9818bb92aa488675
  variant: sgp
  seed: 2
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 0d2e71b54abda08f
  variant: sgp
  seed: 3
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: e82b065bf7d7d364
  variant: sgp
  seed: 4
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: feaa5f4f62de4f9c
  variant: sgp
  seed: 5
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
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
- run_id: 20a37461e86268fc
  variant: sgp
  seed: 1
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 772a0cb7bc825acf
  variant: sgp
  seed: 2
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: ca15124d9d13a1f9
  variant: sgp
  seed: 3
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 124580a634309f88
  variant: sgp
  seed: 4
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 1b1f087673458dbb
  variant: sgp
  seed: 5
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
