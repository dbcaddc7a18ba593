name: t
datum: {lat_deg: 56, lon_deg: 10}
no_go_zones: [{name: z, kind: pond, polygon_m: [[-1, -1], [1, -1], [1, 1], [-1, 1]]}]
