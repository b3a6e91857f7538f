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
- run_id: a37816d5a23eb2b4
  variant: png
  seed: 6
  grid:
    comms.map_loss: 0.0
- run_id: 43fb42bddc55e5ed
  variant: png
  seed: 7
  grid:
    comms.map_loss: 0.0
- run_id: dd42ff7f28609dd4
  variant: png
  seed: 8
  grid:
    comms.map_loss: 0.0
- run_id: 8107eb84f1aa8bc1
  variant: png
  seed: 9
  grid:
    comms.map_loss: 0.0
- run_id: d6c83bbe1713c231
  variant: png
  seed: 10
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
- run_id: e3b4c71c07cc416e
  variant: png
  seed: 6
  grid:
    comms.map_loss: 0.2
- run_id: 4725a6c0e3363777
  variant: png
  seed: 7
  grid:
    comms.map_loss: 0.2
- run_id: aebc99b647b04ba6
  variant: png
  seed: 8
  grid:
    comms.map_loss: 0.2
- run_id: 7a81f98fb32b2923
  variant: png
  seed: 9
  grid:
    comms.map_loss: 0.2
- run_id: 0bcfe78bcdc22319
  variant: png
  seed: 10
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
- run_id: 58665c32d4544afd
  variant: png
  seed: 6
  grid:
    comms.map_loss: 0.4
- run_id: 5dfb2164804e646d
  variant: png
  seed: 7
  grid:
    comms.map_loss: 0.4
- run_id: 664ca4e82055e629
  variant: png
  seed: 8
  grid:
    comms.map_loss: 0.4
- run_id: d03e44f657f13497
  variant: png
  seed: 9
  grid:
    comms.map_loss: 0.4
- run_id: fe8383bc8a061682
  variant: png
  seed: 10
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
- run_id: 42541c0ab52cdad7
  variant: png
  seed: 6
  grid:
    comms.map_loss: 0.6
- run_id: 467f08aad073e18e
  variant: png
  seed: 7
  grid:
    comms.map_loss: 0.6
- run_id: 032d0f3952b3728f
  variant: png
  seed: 8
  grid:
    comms.map_loss: 0.6
- run_id: 956c7e489346d342
  variant: png
  seed: 9
  grid:
    comms.map_loss: 0.6
- run_id: fb0db028bdd97958
  variant: png
  seed: 10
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
- run_id: 2607e74fa5f9fef5
  variant: png
  seed: 6
  grid:
    comms.map_loss: 0.8
- run_id: 742fa98a74f4dd0b
  variant: png
  seed: 7
  grid:
    comms.map_loss: 0.8
- run_id: 854e213c474a8764
  variant: png
  seed: 8
  grid:
    comms.map_loss: 0.8
- run_id: b1e07cef71847d7c
  variant: png
  seed: 9
  grid:
    comms.map_loss: 0.8
- run_id: 313eaa81ab6d7e7d
  variant: png
  seed: 10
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
- run_id: 60997d34bb915f58
  variant: ido
  seed: 6
  grid:
    comms.map_loss: 0.0
- run_id: 910efa7187df2a20
  variant: ido
  seed: 7
  grid:
    comms.map_loss: 0.0
- run_id: 313ca1162db7948d
  variant: ido
  seed: 8
  grid:
    comms.map_loss: 0.0
- run_id: 80164d5ea4060e9d
  variant: ido
  seed: 9
  grid:
    comms.map_loss: 0.0
- run_id: d12becab848143fa
  variant: ido
  seed: 10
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
- run_id: a166c69914ef7c2f
  variant: ido
  seed: 6
  grid:
    comms.map_loss: 0.2
- run_id: dad5ca183ee7a1cd
  variant: ido
  seed: 7
  grid:
    comms.map_loss: 0.2
- run_id: 384daeb55f3ec9a9
  variant: ido
  seed: 8
  grid:
    comms.map_loss: 0.2
- run_id: 11c8a64f7aa9cacf
  variant: ido
  seed: 9
  grid:
    comms.map_loss: 0.2
- run_id: 3a3e309a5204b254
  variant: ido
  seed: 10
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
- run_id: 715a18f81534a504
  variant: ido
  seed: 6
  grid:
    comms.map_loss: 0.4
- run_id: 5652b6502adb6700
  variant: ido
  seed: 7
  grid:
    comms.map_loss: 0.4
- run_id: 4154187daf501a74
  variant: ido
  seed: 8
  grid:
    comms.map_loss: 0.4
- run_id: 87206dfaa11f6c36
  variant: ido
  seed: 9
  grid:
    comms.map_loss: 0.4
- run_id: 44b5bb545981ca8c
  variant: ido
  seed: 10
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
- run_id: 8da2dba8bee41138
  variant: ido
  seed: 6
  grid:
    comms.map_loss: 0.6
- run_id: e1ea3fb5cd198fbb
  variant: ido
  seed: 7
  grid:
    comms.map_loss: 0.6
- run_id: 02bc2a4bd98c9758
  variant: ido
  seed: 8
  grid:
    comms.map_loss: 0.6
- run_id: be578c3a04e125b3
  variant: ido
  seed: 9
  grid:
    comms.map_loss: 0.6
- run_id: 19e326471597c8d3
  variant: ido
  seed: 10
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
- run_id: 059fb68e96f9c729
  variant: ido
  seed: 6
  grid:
    comms.map_loss: 0.8
- run_id: 90d8928d6910a96b
  variant: ido
  seed: 7
  grid:
    comms.map_loss: 0.8
- run_id: eae0763e04ebfae5
  variant: ido
  seed: 8
  grid:
    comms.map_loss: 0.8
- run_id: 7a888db804575424
  variant: ido
  seed: 9
  grid:
    comms.map_loss: 0.8
- run_id: 961eeca31034cb14
  variant: ido
  seed: 10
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
- run_id: 074676a1ab287a87
  variant: id
  seed: 6
  grid:
    comms.map_loss: 0.0
- run_id: f1a02ac8ad3b30bb
  variant: id
  seed: 7
  grid:
    comms.map_loss: 0.0
- run_id: 47973656c74b1c9e
  variant: id
  seed: 8
  grid:
    comms.map_loss: 0.0
- run_id: ad0fc536345e4ec4
  variant: id
  seed: 9
  grid:
    comms.map_loss: 0.0
- run_id: 5028cf93a7e18ede
  variant: id
  seed: 10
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
- run_id: ea8bde9f37b0066f
  variant: id
  seed: 6
  grid:
    comms.map_loss: 0.2
- run_id: bd7d0d6540df00ce
  variant: id
  seed: 7
  grid:
    comms.map_loss: 0.2
- run_id: bc80761ead97b3f7
  variant: id
  seed: 8
  grid:
    comms.map_loss: 0.2
- run_id: ae259e8268ec4e76
  variant: id
  seed: 9
  grid:
    comms.map_loss: 0.2
- run_id: 1981f9708807183f
  variant: id
  seed: 10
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
- run_id: 3ba7fe44a9fb8050
  variant: id
  seed: 6
  grid:
    comms.map_loss: 0.4
- run_id: a132e2974a522858
  variant: id
  seed: 7
  grid:
    comms.map_loss: 0.4
- run_id: 04dd8badd3bc926e
  variant: id
  seed: 8
  grid:
    comms.map_loss: 0.4
- run_id: 35fb4eb12f31df7e
  variant: id
  seed: 9
  grid:
    comms.map_loss: 0.4
- run_id: 2b3e4b905fd4fb43
  variant: id
  seed: 10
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
- run_id: 03cdc59f67a53eea
  variant: id
  seed: 6
  grid:
    comms.map_loss: 0.6
- run_id: f2dee6aa831ba948
  variant: id
  seed: 7
  grid:
    comms.map_loss: 0.6
- run_id: f9f45285079ea57c
  variant: id
  seed: 8
  grid:
    comms.map_loss: 0.6
- run_id: 3104c54c4880eafc
  variant: id
  seed: 9
  grid:
    comms.map_loss: 0.6
- run_id: 8e975bd7697d7b47
  variant: id
  seed: 10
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
- run_id: 1d2bfbef6ad4d662
  variant: id
  seed: 6
  grid:
    comms.map_loss: 0.8
- run_id: 044fd723183cd83f
  variant: id
  seed: 7
  grid:
    comms.map_loss: 0.8
- run_id: 986d898fa20526e9
  variant: id
  seed: 8
  grid:
    comms.map_loss: 0.8
- run_id: 4306a53868da3599
  variant: id
  seed: 9
  grid:
    comms.map_loss: 0.8
- run_id: 360f793d2cda2259
  variant: id
  seed: 10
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
- run_id: aeae4c6a667672d2
  variant: pca-f
  seed: 6
  grid:
    comms.map_loss: 0.0
- run_id: dd456781a607410f
  variant: pca-f
  seed: 7
  grid:
    comms.map_loss: 0.0
- run_id: 562489c31cb1b2a6
  variant: pca-f
  seed: 8
  grid:
    comms.map_loss: 0.0
- run_id: 71063d48d1fe4fea
  variant: pca-f
  seed: 9
  grid:
    comms.map_loss: 0.0
- run_id: 378e2f325ef6ed12
  variant: pca-f
  seed: 10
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
- run_id: c51de671823fc9e2
  variant: pca-f
  seed: 6
  grid:
    comms.map_loss: 0.2
- run_id: 1c1d4b762885e6ce
  variant: pca-f
  seed: 7
  grid:
    comms.map_loss: 0.2
- run_id: 0293a998f8f209a3
  variant: pca-f
  seed: 8
  grid:
    comms.map_loss: 0.2
- run_id: 483cb9e2d2ff650d
  variant: pca-f
  seed: 9
  grid:
    comms.map_loss: 0.2
- run_id: 407aa544fd35fb1c
  variant: pca-f
  seed: 10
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
- run_id: 0105a53b16b4f5b8
  variant: pca-f
  seed: 6
  grid:
    comms.map_loss: 0.4
- run_id: 8b00e24ca043407d
  variant: pca-f
  seed: 7
  grid:
    comms.map_loss: 0.4
- run_id: ca9ec1e0246d48da
  variant: pca-f
  seed: 8
  grid:
    comms.map_loss: 0.4
- run_id: 82b3c76f65eb2ea5
  variant: pca-f
  seed: 9
  grid:
    comms.map_loss: 0.4
- run_id: 0fc4cb80ab59405b
  variant: pca-f
  seed: 10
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
- run_id: 81ba52609ae162fa
  variant: pca-f
  seed: 6
  grid:
    comms.map_loss: 0.6
- run_id: 5ad314d068f2d5db
  variant: pca-f
  seed: 7
  grid:
    comms.map_loss: 0.6
- run_id: 73e2e6d2aa207739
  variant: pca-f
  seed: 8
  grid:
    comms.map_loss: 0.6
- run_id: 8db7acf1725488bf
  variant: pca-f
  seed: 9
  grid:
    comms.map_loss: 0.6
- run_id: 9bc6563c694d4d55
  variant: pca-f
  seed: 10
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
- run_id: b7b1842d59e9dbc4
  variant: pca-f
  seed: 6
  grid:
    comms.map_loss: 0.8
- run_id: 561158256b72f5bc
  variant: pca-f
  seed: 7
  grid:
    comms.map_loss: 0.8
- run_id: afb36fc3be929224
  variant: pca-f
  seed: 8
  grid:
    comms.map_loss: 0.8
- run_id: f9254a267474f2b3
  variant: pca-f
  seed: 9
  grid:
    comms.map_loss: 0.8
- run_id: 5d1a2fb3e21a48bf
  variant: pca-f
  seed: 10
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
- run_id: 2507a64dea939d9a
  variant: pca-s
  seed: 6
  grid:
    comms.map_loss: 0.0
- run_id: 3f44e923c5395bd6
  variant: pca-s
  seed: 7
  grid:
    comms.map_loss: 0.0
- run_id: 30d0374e5f5c46cf
  variant: pca-s
  seed: 8
  grid:
    comms.map_loss: 0.0
- run_id: 67b8f1a725ce3779
  variant: pca-s
  seed: 9
  grid:
    comms.map_loss: 0.0
- run_id: 34c3ea8b096a717c
  variant: pca-s
  seed: 10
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
- run_id: 8ff28e9de9d0b5dd
  variant: pca-s
  seed: 6
  grid:
    comms.map_loss: 0.2
- run_id: e996bf68f422835a
  variant: pca-s
  seed: 7
  grid:
    comms.map_loss: 0.2
- run_id: d12e1beb33e064a0
  variant: pca-s
  seed: 8
  grid:
    comms.map_loss: 0.2
- run_id: 8bc8a7688592868f
  variant: pca-s
  seed: 9
  grid:
    comms.map_loss: 0.2
- run_id: dad5fbea1b02420c
  variant: pca-s
  seed: 10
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
- run_id: b6324e1fae662503
  variant: pca-s
  seed: 6
  grid:
    comms.map_loss: 0.4
- run_id: 7a530d43e614c50e
  variant: pca-s
  seed: 7
  grid:
    comms.map_loss: 0.4
- run_id: 1326df62028de62d
  variant: pca-s
  seed: 8
  grid:
    comms.map_loss: 0.4
- run_id: 900ac85b71b946e1
  variant: pca-s
  seed: 9
  grid:
    comms.map_loss: 0.4
- run_id: c11119dc0efb1487
  variant: pca-s
  seed: 10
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
- run_id: ba7918e4adc6441b
  variant: pca-s
  seed: 6
  grid:
    comms.map_loss: 0.6
- run_id: 2cfea9bf62bf0187
  variant: pca-s
  seed: 7
  grid:
    comms.map_loss: 0.6
- run_id: a8312eb52fd602b6
  variant: pca-s
  seed: 8
  grid:
    comms.map_loss: 0.6
- run_id: 72154b5ef681bf3b
  variant: pca-s
  seed: 9
  grid:
    comms.map_loss: 0.6
- run_id: c647dba210dd0aaf
  variant: pca-s
  seed: 10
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
- run_id: 9a82c66908f647fa
  variant: pca-s
  seed: 6
  grid:
    comms.map_loss: 0.8
- run_id: da2e3ad444a1a275
  variant: pca-s
  seed: 7
  grid:
    comms.map_loss: 0.8
- run_id: 375af46d41112557
  variant: pca-s
  seed: 8
  grid:
    comms.map_loss: 0.8
- run_id: 74f13b4b0830e776
  variant: pca-s
  seed: 9
  grid:
    comms.map_loss: 0.8
- run_id: 056821ca509fecd8
  variant: pca-s
  seed: 10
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
- run_id: 3d05e03437c90e50
  variant: sgp
  seed: 6
  grid:
    comms.map_loss: 0.0
- run_id: 5bb1099f40332391
  variant: sgp
  seed: 7
  grid:
    comms.map_loss: 0.0
- run_id: c3cce39839c46784
  variant: sgp
  seed: 8
  grid:
    comms.map_loss: 0.0
- run_id: 385fb3441d6c38e1
  variant: sgp
  seed: 9
  grid:
    comms.map_loss: 0.0
- run_id: dc557862d1710843
  variant: sgp
  seed: 10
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
- run_id: 8ef92251cbd6792e
  variant: sgp
  seed: 6
  grid:
    comms.map_loss: 0.2
- run_id: 8d8e776d75efd4e4
  variant: sgp
  seed: 7
  grid:
    comms.map_loss: 0.2
- run_id: 245010b1165d075e
  variant: sgp
  seed: 8
  grid:
    comms.map_loss: 0.2
- run_id: 145f72d4dff5ad1a
  variant: sgp
  seed: 9
  grid:
    comms.map_loss: 0.2
- run_id: fcc38db7195c5935
  variant: sgp
  seed: 10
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
- run_id: b6f117ac16e93e41
  variant: sgp
  seed: 6
  grid:
    comms.map_loss: 0.4
- run_id: 266cafadd5743b4c
  variant: sgp
  seed: 7
  grid:
    comms.map_loss: 0.4
- run_id: f7edafbf2634c46b
  variant: sgp
  seed: 8
  grid:
    comms.map_loss: 0.4
- run_id: 4cf80108a646bb44
  variant: sgp
  seed: 9
  grid:
    comms.map_loss: 0.4
- run_id: 1012481976dbc815
  variant: sgp
  seed: 10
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
- run_id: 25a23b40d3b840ff
  variant: sgp
  seed: 6
  grid:
    comms.map_loss: 0.6
- run_id: bb7d38878b6b73f6
  variant: sgp
  seed: 7
  grid:
    comms.map_loss: 0.6
- run_id: 4e83eb46bdfc0c19
  variant: sgp
  seed: 8
  grid:
    comms.map_loss: 0.6
- run_id: d59ee5f97c579b94
  variant: sgp
  seed: 9
  grid:
    comms.map_loss: 0.6
- run_id: 93026a57db292ef6
  variant: sgp
  seed: 10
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
- run_id: 638d95b3b04ba714
  variant: sgp
  seed: 6
  grid:
    comms.map_loss: 0.8
- run_id: 08d6c1423d189a17
  variant: sgp
  seed: 7
  grid:
    comms.map_loss: 0.8
- run_id: 853981ba3b4265b5
  variant: sgp
  seed: 8
  grid:
    comms.map_loss: 0.8
- run_id: c09881a5c213ec57
  variant: sgp
  seed: 9
  grid:
    comms.map_loss: 0.8
- run_id: eea021601010affd
  variant: sgp
  seed: 10
  grid:
    comms.map_loss: 0.8
