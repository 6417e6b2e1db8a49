# Held-out test town (the paper's Town 02): the target's look and vehicle, another layout and geometry.
name: test
role: test
grid: [3, 4]
block_length: 65.0
block_jitter: 0.25
drop_roads: 0.1
lane_width: 3.4
turn_radius: 9.0
curvature: 0.4
bend_angle: 0.5
road_color: [60, 68, 92]
offroad_color: [205, 210, 220]
lane_line_color: [245, 200, 40]
centre_line_color: [245, 200, 40]
texture: 8.0
vehicle_color: [180, 30, 60]
ego_color: [250, 120, 200]
obstacle_color: [20, 120, 90]
cruise_speed: 8.0
max_lateral_accel: 2.5
camera_scale: 0.4
traffic_vehicles: 4
parked_obstacles: 6
offroad_limit: null
layout_seed: 202
