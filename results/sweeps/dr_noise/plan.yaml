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
- run_id: 6e02338432098eed
  variant: png
  seed: 6
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: bb86ff3aac043909
  variant: png
  seed: 7
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 0147a270554766b7
  variant: png
  seed: 8
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: a34089adc3637f52
  variant: png
  seed: 9
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: b3e6acf6b301d0f0
  variant: png
  seed: 10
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
- run_id: 67a725531f5900d4
  variant: png
  seed: 6
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 390775025a78cfdc
  variant: png
  seed: 7
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 730e886af0b92c7f
  variant: png
  seed: 8
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 84afc20bdb2f5fc0
  variant: png
  seed: 9
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 64dc09da01ab9ed6
  variant: png
  seed: 10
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
- run_id: c9547702f2e74a7d
  variant: png
  seed: 6
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: b7d9d71e57cf488f
  variant: png
  seed: 7
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 59c9e807b8d8def4
  variant: png
  seed: 8
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 1c7852382440dedf
  variant: png
  seed: 9
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 46c2be3b7c67aaed
  variant: png
  seed: 10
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
- run_id: c571c317bc7df18c
  variant: png
  seed: 6
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: b8067a4ff73335c7
  variant: png
  seed: 7
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 7a9eacddec6aed88
  variant: png
  seed: 8
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: e2019a15316b420d
  variant: png
  seed: 9
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 7148754d37129422
  variant: png
  seed: 10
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
- run_id: 74bf7912a6bddb74
  variant: png
  seed: 6
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: eb3e97d1719e3623
  variant: png
  seed: 7
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: a145a73a1cee9f89
  variant: png
  seed: 8
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 351ff5743affac24
  variant: png
  seed: 9
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 6c8e681bac6569dc
  variant: png
  seed: 10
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
- run_id: 7f5683d7f149afb2
  variant: png
  seed: 6
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 165f9d9e7d975cb6
  variant: png
  seed: 7
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 521fbc8cafef284c
  variant: png
  seed: 8
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 8c191ce102e75b85
  variant: png
  seed: 9
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 0007f988b5db3c17
  variant: png
  seed: 10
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
- run_id: 78aaafe3576f0d68
  variant: png
  seed: 6
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 4156d741b8983157
  variant: png
  seed: 7
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 60658e649f6bec93
  variant: png
  seed: 8
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 952a65171f33abeb
  variant: png
  seed: 9
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 2a29a9451a8e3bd0
  variant: png
  seed: 10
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
- run_id: 0b18adb800c6dbcb
  variant: png
  seed: 6
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 2545c66bd569457b
  variant: png
  seed: 7
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 227204c4e04e4198
  variant: png
  seed: 8
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 5733d68af24d681f
  variant: png
  seed: 9
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 48fafdaee300802b
  variant: png
  seed: 10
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
- run_id: a37816d5a23eb2b4
  variant: png
  seed: 6
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 43fb42bddc55e5ed
  variant: png
  seed: 7
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: dd42ff7f28609dd4
  variant: png
  seed: 8
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 8107eb84f1aa8bc1
  variant: png
  seed: 9
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: d6c83bbe1713c231
  variant: png
  seed: 10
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
- run_id: 58665c32d4544afd
  variant: png
  seed: 6
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 5dfb2164804e646d
  variant: png
  seed: 7
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 664ca4e82055e629
  variant: png
  seed: 8
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: d03e44f657f13497
  variant: png
  seed: 9
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: fe8383bc8a061682
  variant: png
  seed: 10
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
- run_id: 4d85a35f142069c8
  variant: ido
  seed: 6
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: db5b277675b7457b
  variant: ido
  seed: 7
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: cf79bb508af6d962
  variant: ido
  seed: 8
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: d8af5dcbd3f82f15
  variant: ido
  seed: 9
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 311daea92ed2645b
  variant: ido
  seed: 10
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
- run_id: 29362587ad0861f3
  variant: ido
  seed: 6
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 70d7e3198d58ad40
  variant: ido
  seed: 7
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 34435f2d18da68e6
  variant: ido
  seed: 8
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: c04c9da950fad8c1
  variant: ido
  seed: 9
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: fae220a8023c8e8d
  variant: ido
  seed: 10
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
- run_id: 141b8f68060adcea
  variant: ido
  seed: 6
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 53847c168cf1820c
  variant: ido
  seed: 7
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 5ebb1d21eed579b0
  variant: ido
  seed: 8
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 318d01a3c5bce150
  variant: ido
  seed: 9
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: fbfccf39b519ea96
  variant: ido
  seed: 10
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
- run_id: f2362ea379dad0cc
  variant: ido
  seed: 6
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 785703086f53d9b8
  variant: ido
  seed: 7
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: f7bbd182bc007d93
  variant: ido
  seed: 8
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 42dd7834651b2ce7
  variant: ido
  seed: 9
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 82520b800ba019a9
  variant: ido
  seed: 10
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
- run_id: c492a8f2e0a904c5
  variant: ido
  seed: 6
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 681c89feb00cea54
  variant: ido
  seed: 7
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 1e1b27927625a867
  variant: ido
  seed: 8
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 1ebd74eb7cc313aa
  variant: ido
  seed: 9
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: c4d81f27cba33a28
  variant: ido
  seed: 10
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
- run_id: 8af0d2b5a42073ad
  variant: ido
  seed: 6
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: a0e94fbb1a51fe79
  variant: ido
  seed: 7
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: d51343cecc151346
  variant: ido
  seed: 8
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 55624d9dc0917c1a
  variant: ido
  seed: 9
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 45f7f9778b9e21be
  variant: ido
  seed: 10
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
- run_id: 9f0d89198d96ca96
  variant: ido
  seed: 6
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 8bbb2cc58e1d4589
  variant: ido
  seed: 7
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: c14b96785c88024c
  variant: ido
  seed: 8
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 5f51cfeea32c4e17
  variant: ido
  seed: 9
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 7bdab0a0f8c0c90e
  variant: ido
  seed: 10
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
- run_id: 160a58f588267d7a
  variant: ido
  seed: 6
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 9f8bc843d6d898ad
  variant: ido
  seed: 7
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 7437ffd955177328
  variant: ido
  seed: 8
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: f2d9a18ed69f8994
  variant: ido
  seed: 9
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: deb73e3d218f033a
  variant: ido
  seed: 10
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
- run_id: 60997d34bb915f58
  variant: ido
  seed: 6
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 910efa7187df2a20
  variant: ido
  seed: 7
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 313ca1162db7948d
  variant: ido
  seed: 8
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 80164d5ea4060e9d
  variant: ido
  seed: 9
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: d12becab848143fa
  variant: ido
  seed: 10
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
- run_id: 715a18f81534a504
  variant: ido
  seed: 6
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 5652b6502adb6700
  variant: ido
  seed: 7
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 4154187daf501a74
  variant: ido
  seed: 8
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 87206dfaa11f6c36
  variant: ido
  seed: 9
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 44b5bb545981ca8c
  variant: ido
  seed: 10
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
- run_id: a15f89809e40ba87
  variant: id
  seed: 6
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: bde63af488f8dc26
  variant: id
  seed: 7
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: c90566e9d2501df2
  variant: id
  seed: 8
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: e4a2fc09ea489342
  variant: id
  seed: 9
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: dfd186502c719cb6
  variant: id
  seed: 10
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
- run_id: d264ff222e7d228a
  variant: id
  seed: 6
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: f3b3503aa9b20b00
  variant: id
  seed: 7
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 862148ff2db9eb97
  variant: id
  seed: 8
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: ef3c5bf9ded65f61
  variant: id
  seed: 9
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 6dc1b67084b87dd1
  variant: id
  seed: 10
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
- run_id: 0778c9df24089c5d
  variant: id
  seed: 6
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 9ba26117f4674bfd
  variant: id
  seed: 7
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 7a6b2cd9bb69a737
  variant: id
  seed: 8
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: d2cdbc2c488ab775
  variant: id
  seed: 9
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: d2024023f343f453
  variant: id
  seed: 10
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
- run_id: 0a298b1c0557cb42
  variant: id
  seed: 6
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 4c66b0bae5ebd9e0
  variant: id
  seed: 7
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: b88e3ec9b258b17b
  variant: id
  seed: 8
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 546ec2ca44d3fbc5
  variant: id
  seed: 9
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 747020c773ed12d4
  variant: id
  seed: 10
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
- run_id: 56b70266bb7959e3
  variant: id
  seed: 6
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: d3c6960352039118
  variant: id
  seed: 7
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 1d706ab11620f932
  variant: id
  seed: 8
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 77ed5517ae2e5821
  variant: id
  seed: 9
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: ba0a2ceb86de5c40
  variant: id
  seed: 10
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
- run_id: 967e9aa514cbf4bf
  variant: id
  seed: 6
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 9133cbe58edee5cc
  variant: id
  seed: 7
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: eed1c92ebd6013c0
  variant: id
  seed: 8
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: a0ff95b402dbbd76
  variant: id
  seed: 9
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 7ada0c9495d3a734
  variant: id
  seed: 10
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
- run_id: 65b5d988036fd790
  variant: id
  seed: 6
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 9285be792b558dcd
  variant: id
  seed: 7
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 382579eb747fc734
  variant: id
  seed: 8
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: c4f8959dc55d4f79
  variant: id
  seed: 9
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 02a7df834be5b449
  variant: id
  seed: 10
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
- run_id: 16f16bcc21f693f5
  variant: id
  seed: 6
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 0ec97911419364dd
  variant: id
  seed: 7
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: c464d12917763008
  variant: id
  seed: 8
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 54d47f2cdf62b978
  variant: id
  seed: 9
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: cad6764b9b81a6df
  variant: id
  seed: 10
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
- run_id: 074676a1ab287a87
  variant: id
  seed: 6
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: f1a02ac8ad3b30bb
  variant: id
  seed: 7
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 47973656c74b1c9e
  variant: id
  seed: 8
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: ad0fc536345e4ec4
  variant: id
  seed: 9
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 5028cf93a7e18ede
  variant: id
  seed: 10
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
- run_id: 3ba7fe44a9fb8050
  variant: id
  seed: 6
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: a132e2974a522858
  variant: id
  seed: 7
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 04dd8badd3bc926e
  variant: id
  seed: 8
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 35fb4eb12f31df7e
  variant: id
  seed: 9
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 2b3e4b905fd4fb43
  variant: id
  seed: 10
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
- run_id: 73dc35f62395767c
  variant: pca-f
  seed: 6
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: a1c7e33ba9408fa9
  variant: pca-f
  seed: 7
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 53efef7c183a4f06
  variant: pca-f
  seed: 8
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: ac6b392349f233fb
  variant: pca-f
  seed: 9
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 164ee7123bd61e49
  variant: pca-f
  seed: 10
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
- run_id: f266fcd6bb13b340
  variant: pca-f
  seed: 6
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: af4635f30def6e5f
  variant: pca-f
  seed: 7
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 29d70e57a7ffe261
  variant: pca-f
  seed: 8
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: bf0954b3e0018453
  variant: pca-f
  seed: 9
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 0a8b5300d69a7cc3
  variant: pca-f
  seed: 10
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
- run_id: a76f5f82e7a893c1
  variant: pca-f
  seed: 6
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 450b0beda2f275fa
  variant: pca-f
  seed: 7
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 3f491e0f67ce5ba9
  variant: pca-f
  seed: 8
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 4ad9c5299f8c20a8
  variant: pca-f
  seed: 9
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 42d7a18d483578da
  variant: pca-f
  seed: 10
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
- run_id: dd1f3b93048b3b57
  variant: pca-f
  seed: 6
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: d6574338bd36f849
  variant: pca-f
  seed: 7
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: e76cc441bacf365b
  variant: pca-f
  seed: 8
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: b5bea565b09f80ff
  variant: pca-f
  seed: 9
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: ce7e4e9e73bfcc84
  variant: pca-f
  seed: 10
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
- run_id: d05e14b60d95b309
  variant: pca-f
  seed: 6
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 9a5a264418949dec
  variant: pca-f
  seed: 7
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 15f113603453590b
  variant: pca-f
  seed: 8
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: a7ef12e1aaca1831
  variant: pca-f
  seed: 9
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 062c7066d976f2f6
  variant: pca-f
  seed: 10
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
- run_id: 0d0515c1a5d225a5
  variant: pca-f
  seed: 6
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 6f00a77e1001f045
  variant: pca-f
  seed: 7
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: c58cc73fbf0d4cd7
  variant: pca-f
  seed: 8
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: acd7c117290b3bf2
  variant: pca-f
  seed: 9
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 49868cce06e4549b
  variant: pca-f
  seed: 10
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
- run_id: 2f734cf93e745276
  variant: pca-f
  seed: 6
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 5fb34655bbedb1f0
  variant: pca-f
  seed: 7
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 18ed63067a7141d6
  variant: pca-f
  seed: 8
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: fc57536184c0c250
  variant: pca-f
  seed: 9
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 2d1a948a89fb7bab
  variant: pca-f
  seed: 10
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
- run_id: 143337faa1ff78c2
  variant: pca-f
  seed: 6
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 4746e86d9448b5d8
  variant: pca-f
  seed: 7
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 9d25e274a6b36db8
  variant: pca-f
  seed: 8
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 44bf694a3abe9560
  variant: pca-f
  seed: 9
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 586aa3144ab3a0ed
  variant: pca-f
  seed: 10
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
- run_id: aeae4c6a667672d2
  variant: pca-f
  seed: 6
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: dd456781a607410f
  variant: pca-f
  seed: 7
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 562489c31cb1b2a6
  variant: pca-f
  seed: 8
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 71063d48d1fe4fea
  variant: pca-f
  seed: 9
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 378e2f325ef6ed12
  variant: pca-f
  seed: 10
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
- run_id: 0105a53b16b4f5b8
  variant: pca-f
  seed: 6
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 8b00e24ca043407d
  variant: pca-f
  seed: 7
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: ca9ec1e0246d48da
  variant: pca-f
  seed: 8
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 82b3c76f65eb2ea5
  variant: pca-f
  seed: 9
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 0fc4cb80ab59405b
  variant: pca-f
  seed: 10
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
- run_id: 8c9a8939f0538c2b
  variant: pca-s
  seed: 6
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 288f81e3076306bd
  variant: pca-s
  seed: 7
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 1999d1d96bf42aae
  variant: pca-s
  seed: 8
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 46e0c762bbdae592
  variant: pca-s
  seed: 9
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: ef0cf4e0ee20800d
  variant: pca-s
  seed: 10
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
- run_id: c2f81898937adf16
  variant: pca-s
  seed: 6
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 947408f57e69e6f8
  variant: pca-s
  seed: 7
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 7c17ef396674a41a
  variant: pca-s
  seed: 8
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: e82f5869534aa853
  variant: pca-s
  seed: 9
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 578f0bff60401221
  variant: pca-s
  seed: 10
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
- run_id: 4bac4a95257bd1ba
  variant: pca-s
  seed: 6
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: d706be9ce94ec9f6
  variant: pca-s
  seed: 7
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: c8d5428d5c61db7a
  variant: pca-s
  seed: 8
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: ad72f5748f02d12c
  variant: pca-s
  seed: 9
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 24e1ed889f104a67
  variant: pca-s
  seed: 10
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
- run_id: 57cedcc9f43e93c0
  variant: pca-s
  seed: 6
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: cad9c0e4b90ad1f7
  variant: pca-s
  seed: 7
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 050276db209e0106
  variant: pca-s
  seed: 8
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: bd84b8094e8e5fd9
  variant: pca-s
  seed: 9
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: d95b23eba63e400f
  variant: pca-s
  seed: 10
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
- run_id: 407e3c480a0af01e
  variant: pca-s
  seed: 6
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 4c582afdf40fc185
  variant: pca-s
  seed: 7
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 310b21946cbc6d07
  variant: pca-s
  seed: 8
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 43a0449947f28e9f
  variant: pca-s
  seed: 9
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: f1db5c566b6958b2
  variant: pca-s
  seed: 10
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
- run_id: 008e298409d081ad
  variant: pca-s
  seed: 6
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 931a640902f1cc48
  variant: pca-s
  seed: 7
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 2ae9f725260022cc
  variant: pca-s
  seed: 8
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: de948fcb43045369
  variant: pca-s
  seed: 9
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: d3e3827618ba116c
  variant: pca-s
  seed: 10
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
- run_id: 7b65aab99977568c
  variant: pca-s
  seed: 6
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: e430f02236cc433e
  variant: pca-s
  seed: 7
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: d46f8887eb1549de
  variant: pca-s
  seed: 8
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 92ddf925e23cb84a
  variant: pca-s
  seed: 9
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 797ca3e7ba8e38fc
  variant: pca-s
  seed: 10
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
- run_id: 5679fbccd7ad1baa
  variant: pca-s
  seed: 6
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 4d161d2a4e8abf3e
  variant: pca-s
  seed: 7
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 01d953b63833548a
  variant: pca-s
  seed: 8
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 594888cd952f3b6a
  variant: pca-s
  seed: 9
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 7776da06e6b7415d
  variant: pca-s
  seed: 10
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
- run_id: 2507a64dea939d9a
  variant: pca-s
  seed: 6
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 3f44e923c5395bd6
  variant: pca-s
  seed: 7
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 30d0374e5f5c46cf
  variant: pca-s
  seed: 8
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 67b8f1a725ce3779
  variant: pca-s
  seed: 9
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 34c3ea8b096a717c
  variant: pca-s
  seed: 10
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
- run_id: b6324e1fae662503
  variant: pca-s
  seed: 6
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 7a530d43e614c50e
  variant: pca-s
  seed: 7
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 1326df62028de62d
  variant: pca-s
  seed: 8
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 900ac85b71b946e1
  variant: pca-s
  seed: 9
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: c11119dc0efb1487
  variant: pca-s
  seed: 10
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
- run_id: d7f3aef7c285f3db
  variant: sgp
  seed: 6
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 959c33f124c446af
  variant: sgp
  seed: 7
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: 955f04f3fccdde27
  variant: sgp
  seed: 8
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: a9cd7ae2b7f6e00e
  variant: sgp
  seed: 9
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.0
- run_id: ed65354ce55e83f8
  variant: sgp
  seed: 10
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
- run_id: 228fdbca5fba7d55
  variant: sgp
  seed: 6
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 371808f8a4347f6c
  variant: sgp
  seed: 7
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: da26b6d56eafc5c6
  variant: sgp
  seed: 8
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: e8985c45bafa58b7
  variant: sgp
  seed: 9
  grid:
    dr_noise: 0.01
    comms.map_loss: 0.4
- run_id: 8976875b7960526f
  variant: sgp
  seed: 10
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
- run_id: 0757a3efc82f3c5a
  variant: sgp
  seed: 6
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 21bbe7c71a538ca0
  variant: sgp
  seed: 7
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: 34453bee24523cde
  variant: sgp
  seed: 8
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: ff6bb854e86594ab
  variant: sgp
  seed: 9
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.0
- run_id: ac21302d5d290bae
  variant: sgp
  seed: 10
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
- run_id: c2032668b9c12738
  variant: sgp
  seed: 6
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 69de39b50014df90
  variant: sgp
  seed: 7
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: f2e97d024ac304bc
  variant: sgp
  seed: 8
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: 7e9fd70318c3f80d
  variant: sgp
  seed: 9
  grid:
    dr_noise: 0.02
    comms.map_loss: 0.4
- run_id: c4b2aaef86d497ee
  variant: sgp
  seed: 10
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
- run_id: 465a2ff9741d23c4
  variant: sgp
  seed: 6
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 844d7d82982e3871
  variant: sgp
  seed: 7
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: a6467f173b7c3497
  variant: sgp
  seed: 8
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 95d170225e02527d
  variant: sgp
  seed: 9
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.0
- run_id: 1d1bb3a7c93384df
  variant: sgp
  seed: 10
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
- run_id: a3557d59ede0c0ef
  variant: sgp
  seed: 6
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 2639a28e3a39b4d4
  variant: sgp
  seed: 7
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: f4d3054c3a88662e
  variant: sgp
  seed: 8
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: 4410baa32d2f3b9c
  variant: sgp
  seed: 9
  grid:
    dr_noise: 0.03
    comms.map_loss: 0.4
- run_id: f4ebc4bf7b25dcf0
  variant: sgp
  seed: 10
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
- run_id: 48a333bc78852177
  variant: sgp
  seed: 6
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: fcba3b4c108aacef
  variant: sgp
  seed: 7
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: c97d473306ca5499
  variant: sgp
  seed: 8
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: bd2bbd0c917ea90c
  variant: sgp
  seed: 9
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.0
- run_id: 9d63ed2ef5f6f6ee
  variant: sgp
  seed: 10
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
- run_id: 9617a9d6bade14fa
  variant: sgp
  seed: 6
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: ac51ed8d4a2ece7d
  variant: sgp
  seed: 7
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 290fa72e7078895e
  variant: sgp
  seed: 8
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: 68927037c20dd96d
  variant: sgp
  seed: 9
  grid:
    dr_noise: 0.04
    comms.map_loss: 0.4
- run_id: d3d7a8b535d3d740
  variant: sgp
  seed: 10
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
- run_id: 3d05e03437c90e50
  variant: sgp
  seed: 6
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 5bb1099f40332391
  variant: sgp
  seed: 7
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: c3cce39839c46784
  variant: sgp
  seed: 8
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: 385fb3441d6c38e1
  variant: sgp
  seed: 9
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.0
- run_id: dc557862d1710843
  variant: sgp
  seed: 10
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
- run_id: b6f117ac16e93e41
  variant: sgp
  seed: 6
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 266cafadd5743b4c
  variant: sgp
  seed: 7
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: f7edafbf2634c46b
  variant: sgp
  seed: 8
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 4cf80108a646bb44
  variant: sgp
  seed: 9
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
- run_id: 1012481976dbc815
  variant: sgp
  seed: 10
  grid:
    dr_noise: 0.05
    comms.map_loss: 0.4
