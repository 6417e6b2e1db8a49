# Validation town: the target's look and vehicle, a layout and geometry of its own. Every setting (lr, steps,
# augmentation, controller gains, goal definition) is chosen here; the held-out `test` town is evaluated once
# per final model. Its geometry sits between the target's and the test town's, so choosing on it favours
# neither.
name: val
role: val
grid: [4, 4]
block_length: 62.0
block_jitter: 0.2
drop_roads: 0.12
lane_width: 3.5
turn_radius: 8.8
curvature: 0.35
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
layout_seed: 303
