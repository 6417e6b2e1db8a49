# @package _global_
# Session 20 (issue 18, item 6): the image-goal recipe chosen on val in session 17 (the whole model fine-tuned,
# actions trained for goals 1-4 frames ahead, distance classes up to 8, the goal given 0.75 s ahead), adapted
# from the session-20 shipped backbone with 4 target trajectories, seeds 0-2, each once in the test town with 50
# episodes (outputs/s20/test/image_finetune_act1-4_h0.06_s<seed>; session 17's rows on the old backbone).
#   python -m vint_adapt -m +experiment=s20_test_image
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - /study/test_town
  - override /task: image_finetune
hydra:
  sweep:
    dir: outputs/s20/test
    subdir: ${task.name}_act1-4_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.06
      seed: 0,1,2
