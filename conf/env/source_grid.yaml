# Source town 1 (pretraining): plain grid, grey asphalt on grass, the "standard car".
name: source_grid
role: source
grid: [4, 3]
block_length: 55.0
block_jitter: 0.15
drop_roads: 0.1
lane_width: 3.5
turn_radius: 8.0
curvature: 0.1
bend_angle: 0.4
road_color: [95, 95, 100]
offroad_color: [70, 125, 60]
lane_line_color: [235, 235, 235]
centre_line_color: [235, 235, 235]
texture: 10.0
vehicle_color: [40, 90, 200]
ego_color: [230, 230, 60]
obstacle_color: [200, 60, 50]
cruise_speed: 8.0
max_lateral_accel: 2.5
camera_scale: 0.4
traffic_vehicles: 4
parked_obstacles: 6
offroad_limit: null
layout_seed: 11
