# Source town 2 (pretraining): winding roads, dark asphalt on sand, a slower, closer-looking robot.
name: source_curvy
role: source
grid: [3, 3]
block_length: 70.0
block_jitter: 0.25
drop_roads: 0.0
lane_width: 3.2
turn_radius: 7.0
curvature: 0.8
bend_angle: 0.6
road_color: [55, 55, 60]
offroad_color: [185, 165, 115]
lane_line_color: [240, 240, 240]
centre_line_color: [240, 200, 40]
texture: 14.0
vehicle_color: [60, 160, 80]
ego_color: [240, 120, 30]
obstacle_color: [120, 40, 140]
cruise_speed: 6.0
max_lateral_accel: 2.0
camera_scale: 0.3
traffic_vehicles: 3
parked_obstacles: 5
offroad_limit: null
layout_seed: 23
