controller: {name: blf, params: {kappa1: 112.3, kappa2: 4683.0, K1: 76.72}}
