name: t
datum: {lat_deg: 56, lon_deg: 10}
{a: 1}: 2
