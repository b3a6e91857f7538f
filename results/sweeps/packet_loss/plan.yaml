- run_id: 88d9e8175bef0a86
  variant: png
  seed: 1
  grid:
    comms.map_loss: 0.0
- run_id: 9288868f06f898cb
  variant: png
  seed: 2
  grid:
    comms.map_loss: 0.0
- run_id: cdc165fe470cb255
  variant: png
  seed: 3
  grid:
    comms.map_loss: 0.0
- run_id: 988d437c1bd7834d
  variant: png
  seed: 4
  grid:
    comms.map_loss: 0.0
- run_id: 37da5ccbf45164cc
  variant: png
  seed: 5
  grid:
    comms.map_loss: 0.0
- run_id: a30fdc6c8f52883d
  variant: png
  seed: 1
  grid:
    comms.map_loss: 0.2
- run_id: 73d5b054250dc478
  variant: png
  seed: 2
  grid:
    comms.map_loss: 0.2
- run_id: b375a1425f38018c
  variant: png
  seed: 3
  grid:
    comms.map_loss: 0.2
- run_id: 11019820d2e6878f
  variant: png
  seed: 4
  grid:
    comms.map_loss: 0.2
- run_id: 185c9435e73914ce
  variant: png
  seed: 5
  grid:
    comms.map_loss: 0.2
- run_id: 2e22ccd1c41e66cd
  variant: png
  seed: 1
  grid:
    comms.map_loss: 0.4
- run_id: aba389b7be22f9f1
  variant: png
  seed: 2
  grid:
    comms.map_loss: 0.4
- run_id: 77fd3a2df279eedc
  variant: png
  seed: 3
  grid:
    comms.map_loss: 0.4
- run_id: e66907a8dca43edc
  variant: png
  seed: 4
  grid:
    comms.map_loss: 0.4
- run_id: 74c941fb3427fb8a
  variant: png
  seed: 5
  grid:
    comms.map_loss: 0.4
- run_id: 99c68da4ce75ae9b
  variant: png
  seed: 1
  grid:
    comms.map_loss: 0.6
- run_id: 6aa4c4bcbac7b2ce
  variant: png
  seed: 2
  grid:
    comms.map_loss: 0.6
- run_id: b9167f6e169a24d9
  variant: png
  seed: 3
  grid:
    comms.map_loss: 0.6
- run_id: 5c5e37fcb082f297
  variant: png
  seed: 4
  grid:
    comms.map_loss: 0.6
- run_id: 207c9d45d93dc601
  variant: png
  seed: 5
  grid:
    comms.map_loss: 0.6
- run_id: aa3af0eeda7aec78
  variant: png
  seed: 1
  grid:
    comms.map_loss: 0.8
- run_id: 2a521fc6884eeaa3
  variant: png
  seed: 2
  grid:
    comms.map_loss: 0.8
- run_id: 37779acb05cdd77f
  variant: png
  seed: 3
  grid:
    comms.map_loss: 0.8
- run_id: 08b838795755ee5a
  variant: png
  seed: 4
  grid:
    comms.map_loss: 0.8
- run_id: f6971d4bac61afec
  variant: png
  seed: 5
  grid:
    comms.map_loss: 0.8
- run_id: 898a9370cfb9b4cf
  variant: ido
  seed: 1
  grid:
    comms.map_loss: 0.0
- run_id: cce862bfabbf788d
  variant: ido
  seed: 2
  grid:
    comms.map_loss: 0.0
- run_id: 9e1ed303d294f42c
  variant: ido
  seed: 3
  grid:
    comms.map_loss: 0.0
- run_id: e1941b300e631095
  variant: ido
  seed: 4
  grid:
    comms.map_loss: 0.0
- run_id: e5f9d3edd8649ecc
  variant: ido
  seed: 5
  grid:
    comms.map_loss: 0.0
- run_id: 03d74a509826863d
  variant: ido
  seed: 1
  grid:
    comms.map_loss: 0.2
- run_id: bb29bc820d2ba1db
  variant: ido
  seed: 2
  grid:
    comms.map_loss: 0.2
- run_id: 798f85ea427b1f3a
  variant: ido
  seed: 3
  grid:
    comms.map_loss: 0.2
- run_id: 0786335a7358c46d
  variant: ido
  seed: 4
  grid:
    comms.map_loss: 0.2
- run_id: 414db91ea2262f2e
  variant: ido
  seed: 5
  grid:
    comms.map_loss: 0.2
- run_id: b1c0c3217ebfa317
  variant: ido
  seed: 1
  grid:
    comms.map_loss: 0.4
- run_id: 2b360c8070f077aa
  variant: ido
  seed: 2
  grid:
    comms.map_loss: 0.4
- run_id: 8cc64f0a70b739cf
  variant: ido
  seed: 3
  grid:
    comms.map_loss: 0.4
- run_id: cb18906bbf45867c
  variant: ido
  seed: 4
  grid:
    comms.map_loss: 0.4
- run_id: a7fd45f8ffe284f6
  variant: ido
  seed: 5
  grid:
    comms.map_loss: 0.4
- run_id: 6ea7fff59e7fadcc
  variant: ido
  seed: 1
  grid:
    comms.map_loss: 0.6
- run_id: 4683ee9df1c4ed8b
  variant: ido
  seed: 2
  grid:
    comms.map_loss: 0.6
- run_id: c02f31c9707fd942
  variant: ido
  seed: 3
  grid:
    comms.map_loss: 0.6
- run_id: 69e3b490e427a6cf
  variant: ido
  seed: 4
  grid:
    comms.map_loss: 0.6
- run_id: b8dd78055ba73d25
  variant: ido
  seed: 5
  grid:
    comms.map_loss: 0.6
- run_id: dc2490872a81a1db
  variant: ido
  seed: 1
  grid:
    comms.map_loss: 0.8
- run_id: 4ca13162ef8a7b4a
  variant: ido
  seed: 2
  grid:
    comms.map_loss: 0.8
- run_id: 21450632020305d7
  variant: ido
  seed: 3
  grid:
    comms.map_loss: 0.8
- run_id: c9fb9a80cd078899
  variant: ido
  seed: 4
  grid:
    comms.map_loss: 0.8
- run_id: 7c4a3fe642b262c6
  variant: ido
  seed: 5
  grid:
    comms.map_loss: 0.8
- run_id: 543a50a712a7cd5f
  variant: id
  seed: 1
  grid:
    comms.map_loss: 0.0
- run_id: 359d554c4cdc265c
  variant: id
  seed: 2
  grid:
    comms.map_loss: 0.0
- run_id: 25404d6cd00444d0
  variant: id
  seed: 3
  grid:
    comms.map_loss: 0.0
- run_id: 5948261e74f897fa
  variant: id
  seed: 4
  grid:
    comms.map_loss: 0.0
- run_id: 10c482ffee65c9f4
  variant: id
  seed: 5
  grid:
    comms.map_loss: 0.0
- run_id: 65d4323fbd32853c
  variant: id
  seed: 1
  grid:
    comms.map_loss: 0.2
- run_id: 2b99192e6f050534
  variant: id
  seed: 2
  grid:
    comms.map_loss: 0.2
- run_id: 00e81976a67c2a46
  variant: id
  seed: 3
  grid:
    comms.map_loss: 0.2
- run_id: 1a2f713b423ad07c
  variant: id
  seed: 4
  grid:
    comms.map_loss: 0.2
- run_id: 1ce158614d24a065
  variant: id
  seed: 5
  grid:
    comms.map_loss: 0.2
- run_id: de49aab7b45b19b4
  variant: id
  seed: 1
  grid:
    comms.map_loss: 0.4
- run_id: 45f387fc00fbce3a
  variant: id
  seed: 2
  grid:
    comms.map_loss: 0.4
- run_id: fcdb526010249c6d
  variant: id
  seed: 3
  grid:
    comms.map_loss: 0.4
- run_id: 8556509ddb665e9c
  variant: id
  seed: 4
  grid:
    comms.map_loss: 0.4
- run_id: 1a094f6fd7ed7899
  variant: id
  seed: 5
  grid:
    comms.map_loss: 0.4
- run_id: ffcb5baa7c27c3cd
  variant: id
  seed: 1
  grid:
    comms.map_loss: 0.6
- run_id: 4a9b107b5e4900e8
  variant: id
  seed: 2
  grid:
    comms.map_loss: 0.6
- run_id: 92e7d4f3533fd1c6
  variant: id
  seed: 3
  grid:
    comms.map_loss: 0.6
- run_id: c0dff6d7cca14112
  variant: id
  seed: 4
  grid:
    comms.map_loss: 0.6
- run_id: ffb31f9f0a54b3e9
  variant: id
  seed: 5
  grid:
    comms.map_loss: 0.6
- run_id: a6951e4776a63736
  variant: id
  seed: 1
  grid:
    comms.map_loss: 0.8
- run_id: 831e8150ee9e81b1
  variant: id
  seed: 2
  grid:
    comms.map_loss: 0.8
- run_id: 2755fcd1b5e44b16
  variant: id
  seed: 3
  grid:
    comms.map_loss: 0.8
- run_id: f2bb57f0f9c75caf
  variant: id
  seed: 4
  grid:
    comms.map_loss: 0.8
- run_id: 2f389e47c9302695
  variant: id
  seed: 5
  grid:
    comms.map_loss: 0.8
- run_id: 51954e80a7c49727
  variant: pca-f
  seed: 1
  grid:
    comms.map_loss: 0.0
- run_id: 750283ec3fc28dec
  variant: pca-f
  seed: 2
  grid:
    comms.map_loss: 0.0
- run_id: 0bae7c92f98c0fcb
  variant: pca-f
  seed: 3
  grid:
    comms.map_loss: 0.0
- run_id: 3ec7b03b4941c0cd
  variant: pca-f
  seed: 4
  grid:
    comms.map_loss: 0.0
- run_id: c14e77653a99159e
  variant: pca-f
  seed: 5
  grid:
    comms.map_loss: 0.0
- run_id: 30d880c37034c117
  variant: pca-f
  seed: 1
  grid:
    comms.map_loss: 0.2
- run_id: ce0908ac58440182
  variant: pca-f
  seed: 2
  grid:
    comms.map_loss: 0.2
- run_id: e1daed2120a0126a
  variant: pca-f
  seed: 3
  grid:
    comms.map_loss: 0.2
- run_id: f98baf66fb6a8e2f
  variant: pca-f
  seed: 4
  grid:
    comms.map_loss: 0.2
- run_id: f7d3e28b9e266096
  variant: pca-f
  seed: 5
  grid:
    comms.map_loss: 0.2
- run_id: 8c9dd8c1727730ba
  variant: pca-f
  seed: 1
  grid:
    comms.map_loss: 0.4
- run_id: 5d19b09b4f1951fa
  variant: pca-f
  seed: 2
  grid:
    comms.map_loss: 0.4
- run_id: 34fe1ff50ee5883a
  variant: pca-f
  seed: 3
  grid:
    comms.map_loss: 0.4
- run_id: 999e18744093cecc
  variant: pca-f
  seed: 4
  grid:
    comms.map_loss: 0.4
- run_id: f798201a4491e32d
  variant: pca-f
  seed: 5
  grid:
    comms.map_loss: 0.4
- run_id: 8229f491564cac31
  variant: pca-f
  seed: 1
  grid:
    comms.map_loss: 0.6
- run_id: a7b4e418d39629e2
  variant: pca-f
  seed: 2
  grid:
    comms.map_loss: 0.6
- run_id: e0b5a664dabd1292
  variant: pca-f
  seed: 3
  grid:
    comms.map_loss: 0.6
- run_id: b43e62de1189cc86
  variant: pca-f
  seed: 4
  grid:
    comms.map_loss: 0.6
- run_id: ee6d7ea2ea542a26
  variant: pca-f
  seed: 5
  grid:
    comms.map_loss: 0.6
- run_id: 52b8bed3de37d248
  variant: pca-f
  seed: 1
  grid:
    comms.map_loss: 0.8
- run_id: eecdbd48feccbc7e
  variant: pca-f
  seed: 2
  grid:
    comms.map_loss: 0.8
- run_id: 4d89cc41991769ad
  variant: pca-f
  seed: 3
  grid:
    comms.map_loss: 0.8
- run_id: c49d62cfe3aa3809
  variant: pca-f
  seed: 4
  grid:
    comms.map_loss: 0.8
- run_id: ec8e0763b39434a8
  variant: pca-f
  seed: 5
  grid:
    comms.map_loss: 0.8
- run_id: 0bbc58cc1cfead93
  variant: pca-s
  seed: 1
  grid:
    comms.map_loss: 0.0
- run_id: 18791f614adbb750
  variant: pca-s
  seed: 2
  grid:
    comms.map_loss: 0.0
- run_id: 4f680962efdf1906
  variant: pca-s
  seed: 3
  grid:
    comms.map_loss: 0.0
- run_id: ca5656f5d3f2372d
  variant: pca-s
  seed: 4
  grid:
    comms.map_loss: 0.0
- run_id: 4dce353ef66a6f26
  variant: pca-s
  seed: 5
  grid:
    comms.map_loss: 0.0
- run_id: 49a03c01ff0014b7
  variant: pca-s
  seed: 1
  grid:
    comms.map_loss: 0.2
- run_id: 2288e20811028e22
  variant: pca-s
  seed: 2
  grid:
    comms.map_loss: 0.2
- run_id: 5b43a16566ace884
  variant: pca-s
  seed: 3
  grid:
    comms.map_loss: 0.2
- run_id: 5512e592e4396ce5
  variant: pca-s
  seed: 4
  grid:
    comms.map_loss: 0.2
- run_id: 90067aef12984e33
  variant: pca-s
  seed: 5
  grid:
    comms.map_loss: 0.2
- run_id: 727b4a9f5d420f75
  variant: pca-s
  seed: 1
  grid:
    comms.map_loss: 0.4
- run_id: fe9e4026569ce518
  variant: pca-s
  seed: 2
  grid:
    comms.map_loss: 0.4
- run_id: 1e18925f3c4aae22
  variant: pca-s
  seed: 3
  grid:
    comms.map_loss: 0.4
- run_id: 4b9e20709681765f
  variant: pca-s
  seed: 4
  grid:
    comms.map_loss: 0.4
- run_id: 029a969b119ed00a
  variant: pca-s
  seed: 5
  grid:
    comms.map_loss: 0.4
- run_id: ebb5b7dd3a580251
  variant: pca-s
  seed: 1
  grid:
    comms.map_loss: 0.6
- run_id: 901a60566ddac851
  variant: pca-s
  seed: 2
  grid:
    comms.map_loss: 0.6
- run_id: 7fba35274c0702c6
  variant: pca-s
  seed: 3
  grid:
    comms.map_loss: 0.6
- run_id: d9e86cad23a5f314
  variant: pca-s
  seed: 4
  grid:
    comms.map_loss: 0.6
- run_id: 6c5ab8b098f9b807
  variant: pca-s
  seed: 5
  grid:
    comms.map_loss: 0.6
- run_id: a8a827ff0ff9a87e
  variant: pca-s
  seed: 1
  grid:
    comms.map_loss: 0.8
- run_id: 8d0c9c4a3ea89331
  variant: pca-s
  seed: 2
  grid:
    comms.map_loss: 0.8
- run_id: e66239ecc813ba01
  variant: pca-s
  seed: 3
  grid:
    comms.map_loss: 0.8
- run_id: 0196238cedf41ac0
  variant: pca-s
  seed: 4
  grid:
    comms.map_loss: 0.8
- run_id: 384cf94c627449be
  variant: pca-s
  seed: 5
  grid:
    comms.map_loss: 0.8
- run_id: da18e0af8bbe5b92
  variant: sgp
  seed: 1
  grid:
    comms.map_loss: 0.0
- run_id: 99a5b4950c55e7fa
  variant: sgp
  seed: 2
  grid:
    comms.map_loss: 0.0
- run_id: a1e411c93ff51f38
  variant: sgp
  seed: 3
  grid:
    comms.map_loss: 0.0
- run_id: 656e7611bf553420
  variant: sgp
  seed: 4
  grid:
    comms.map_loss: 0.0
- run_id: fe768d5403fc99e2
  variant: sgp
  seed: 5
  grid:
    comms.map_loss: 0.0
- run_id: 5189c993bad12cf6
  variant: sgp
  seed: 1
  grid:
    comms.map_loss: 0.2
- run_id: b615152504428a6b
  variant: sgp
  seed: 2
  grid:
    comms.map_loss: 0.2
- run_id: 0c0bf95e70875d19
  variant: sgp
  seed: 3
  grid:
    comms.map_loss: 0.2
- run_id: 72b023c762f40141
  variant: sgp
  seed: 4
  grid:
    comms.map_loss: 0.2
- run_id: e8014256b4e77554
  variant: sgp
  seed: 5
  grid:
    comms.map_loss: 0.2
- run_id: 20a37461e86268fc
  variant: sgp
  seed: 1
  grid:
    comms.map_loss: 0.4
- run_id: 772a0cb7bc825acf
  variant: sgp
  seed: 2
  grid:
    comms.map_loss: 0.4
- run_id: ca15124d9d13a1f9
  variant: sgp
  seed: 3
  grid:
    comms.map_loss: 0.4
- run_id: 124580a634309f88
  variant: sgp
  seed: 4
  grid:
    comms.map_loss: 0.4
- run_id: 1b1f087673458dbb
  variant: sgp
  seed: 5
  grid:
    comms.map_loss: 0.4
- run_id: 5096beb34373764a
  variant: sgp
  seed: 1
  grid:
    comms.map_loss: 0.6
- run_id: 19d5881293c316cf
  variant: sgp
  seed: 2
  grid:
    comms.map_loss: 0.6
- run_id: 0d2efb338ba10683
  variant: sgp
  seed: 3
  grid:
    comms.map_loss: 0.6
- run_id: ce2425f80e2322f5
  variant: sgp
  seed: 4
  grid:
    comms.map_loss: 0.6
- run_id: c4bea886c1ec759c
  variant: sgp
  seed: 5
  grid:
    comms.map_loss: 0.6
- run_id: 1ef67eea04d39b7e
  variant: sgp
  seed: 1
  grid:
    comms.map_loss: 0.8
- run_id: ea49ec9f11e2a57f
  variant: sgp
  seed: 2
  grid:
    comms.map_loss: 0.8
- run_id: 28fb449557809d65
  variant: sgp
  seed: 3
  grid:
    comms.map_loss: 0.8
- run_id: 08d4cf5916337538
  variant: sgp
  seed: 4
  grid:
    comms.map_loss: 0.8
- run_id: eb4749dcf1811983
  variant: sgp
  seed: 5
  grid:
    comms.map_loss: 0.8
