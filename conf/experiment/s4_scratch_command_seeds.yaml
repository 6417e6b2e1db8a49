# @package _global_
# Session 4: seeds 1 and 2 of s3_scratch_command, the routing baseline (outputs/study4/seeds/scratch_command_s<seed>).
defaults:
  - s3_scratch_command
hydra:
  sweep:
    dir: outputs/study4
    subdir: seeds/scratch_command_s${seed}
  sweeper:
    params:
      seed: 1,2
