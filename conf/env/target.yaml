# Target town (on-task adaptation data, the paper's CARLA Town 01): a look no source town has
# (blue-grey asphalt, snow-white ground, yellow markings).
name: target
role: target
grid: [4, 3]
block_length: 60.0
block_jitter: 0.2
drop_roads: 0.1
lane_width: 3.6
turn_radius: 8.5
curvature: 0.3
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
layout_seed: 101
