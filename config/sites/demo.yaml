# Demo site: six collars on a 5 m x 5 m grid on a Danish fen, as in the
# paper's navigation trials. Positions are in the map frame (ENU at the datum,
# x east, y north) in metres; a ring may also be given as lat_deg/lon_deg.
name: demo
datum: {lat_deg: 56.2295, lon_deg: 9.5810, alt_m: 62.0}   # near Silkeborg, Denmark (WGS84)
time_zone: Europe/Copenhagen   # IANA zone of the local clock: schedules and their windows
start_pose: {x_m: -1.5, y_m: -1.0, yaw_rad: 0.0}

rings:
  - {name: R1, x_m: 0.0, y_m: 0.0, collar_height_m: 0.05, inner_diameter_m: 0.20}
  - {name: R2, x_m: 2.5, y_m: 0.0, collar_height_m: 0.05, inner_diameter_m: 0.20}
  - {name: R3, x_m: 5.0, y_m: 0.0, collar_height_m: 0.05, inner_diameter_m: 0.20}
  - {name: R4, x_m: 0.0, y_m: 5.0, collar_height_m: 0.05, inner_diameter_m: 0.20}
  - {name: R5, x_m: 2.5, y_m: 5.0, collar_height_m: 0.05, inner_diameter_m: 0.20}
  - {name: R6, x_m: 5.0, y_m: 5.0, collar_height_m: 0.05, inner_diameter_m: 0.20}

# kind: vegetation | pond | collar | boundary | other. A boundary is the area
# the robot must stay inside; every other kind is an area it must not enter.
no_go_zones:
  - name: reed clump
    kind: vegetation
    polygon_m: [[0.8, 2.0], [1.7, 2.1], [1.8, 2.9], [1.1, 3.1], [0.7, 2.6]]
  - name: pond
    kind: pond
    polygon_m: [[3.2, 1.9], [4.4, 2.0], [4.5, 3.0], [3.9, 3.3], [3.1, 2.9]]
  - name: willow
    kind: vegetation
    polygon_m: [[6.6, 2.2], [7.2, 2.2], [7.2, 2.8], [6.6, 2.8]]
  - name: site boundary
    kind: boundary
    polygon_m: [[-3.0, -2.5], [8.0, -2.5], [8.0, 7.5], [-3.0, 7.5]]

# Closed loop driven when no mission runs: around the grid, 1 m outside the
# rows of rings, clear of every no-go zone.
demo_route_m: [[-1.0, -1.0], [6.0, -1.0], [6.0, 6.0], [-1.0, 6.0]]

# Twin only: the physical world beyond what the operator maps (not stored in
# the database, never read by the robot core). Vegetation bends and is pushed
# through; a post stops the robot. Soft and wet ground slip more and sink.
sim:
  slope: {east_m_per_m: 0.0, north_m_per_m: 0.01}   # the fen falls 1 cm per metre to the south
  obstacles:
    - {name: reed 1, kind: vegetation, x_m: 1.1, y_m: 2.5, radius_m: 0.25, height_m: 1.4}
    - {name: reed 2, kind: vegetation, x_m: 1.5, y_m: 2.7, radius_m: 0.2, height_m: 1.2}
    - {name: willow, kind: vegetation, x_m: 6.9, y_m: 2.5, radius_m: 0.3, height_m: 2.5}
    - {name: fence post, kind: post, x_m: 7.6, y_m: -2.2, radius_m: 0.05, height_m: 1.2}
  ground:
    - name: wet hollow
      kind: soft
      polygon_m: [[1.5, -1.8], [3.5, -1.8], [3.5, -0.4], [1.5, -0.4]]
      slip_factor: 2.0
      sinkage_m: 0.04
    - name: pond
      kind: water
      polygon_m: [[3.2, 1.9], [4.4, 2.0], [4.5, 3.0], [3.9, 3.3], [3.1, 2.9]]
      slip_factor: 4.0
      sinkage_m: 0.15
