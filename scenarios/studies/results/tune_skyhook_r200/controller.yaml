controller: {name: skyhook, params: {c_sky: 38410.0}}
