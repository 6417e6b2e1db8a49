# Source town 3 (pretraining): wide lanes and large turns, concrete on dark soil, a fast far-seeing vehicle.
name: source_wide
role: source
grid: [4, 4]
block_length: 65.0
block_jitter: 0.2
drop_roads: 0.15
lane_width: 4.2
turn_radius: 10.0
curvature: 0.25
bend_angle: 0.45
road_color: [150, 150, 145]
offroad_color: [95, 75, 55]
lane_line_color: [250, 250, 250]
centre_line_color: [250, 250, 250]
texture: 12.0
vehicle_color: [200, 200, 210]
ego_color: [20, 200, 220]
obstacle_color: [30, 30, 30]
cruise_speed: 11.0
max_lateral_accel: 3.0
camera_scale: 0.55
traffic_vehicles: 5
parked_obstacles: 6
offroad_limit: null
layout_seed: 37
