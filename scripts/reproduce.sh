#!/usr/bin/env bash
# The reproduction study at CPU scale, block by block (results/README.md has the figures, hardware and times).
# Every block is an experiment config, conf/experiment/<name>.yaml: `python -m vint_adapt -m +experiment=<name>`
# runs its jobs, each in the folder its file names (outputs/study2 ... outputs/study5, outputs/s6), and
# tests/test_experiments.py composes every job of every experiment and checks that each checkpoint a job reads
# is written by an experiment listed above it here. Sessions 2-5 ran earlier collectors and defaults (goals at
# cruise pace, the evaluation after training in the test town, no warmup steps before session 5, pretraining on
# the three hand-made source towns), so re-running their experiments gives today's numbers, not the committed ones
# (results/table.csv names the folders those sessions wrote, some laid out otherwise).
# Sessions 14-19 adapted the then-shipped backbone vint_adapt/weights/vint_source40.pt (session 14's task=pretrain;
# restore it with `git show 95c4123:vint_adapt/weights/vint_source40.pt`); since session 20 the default is
# vint_source80 (the s19_pretrain_bright model), since session 31 vint_source120 (vint_source80 + the two
# shifted pretraining stages of sessions 29-30) and since session 33 vint_source240 (vint_source120 + a shifted
# stage on 240 towns, session 32), so earlier blocks re-run on today's default unless given backbone.checkpoint=
# (restore vint_source80 with `git show e824cf2:vint_adapt/weights/vint_source80.pt`, vint_source120 with
# `git show d4e2ce3:vint_adapt/weights/vint_source120.pt`; session 31's ship script re-exports it for the blocks
# that name it).
#   2-5. pretrain a ViNT (0.2 h per source town, 6 epochs); adapt it on target data (0.01 / 0.02 / 0.06 h
#        requested, whole 60 s trajectories of a 0.1 h pool), scratch on the same data, 800 AdamW steps of batch
#        16 each (4,000 for the equal-compute rows); 50-episode evaluations in the test town.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
PY="$VINT_ADAPT_PY"

# session 2: the plain backbone; the GPS adapter on it (adapter only, or the whole model) against scratch, and
# seeds 1 and 2 of that comparison at 0.02 h; the routing adapter and ViNT-FE against scratch; the recipes'
# short budget (8 epochs); the oracle and straight-driving references (10 episodes each)
"$PY" -m vint_adapt -m +experiment=s2_pretrain
"$PY" -m vint_adapt -m +experiment=s2_gps_frozen
"$PY" -m vint_adapt -m +experiment=s2_gps_adapt
"$PY" -m vint_adapt -m +experiment=s2_scratch_gps
"$PY" -m vint_adapt -m +experiment=s2_scratch_gps_seeds
"$PY" -m vint_adapt -m +experiment=s2_gps_frozen_seeds
"$PY" -m vint_adapt -m +experiment=s2_command_frozen
"$PY" -m vint_adapt -m +experiment=s2_frozen_encoder
"$PY" -m vint_adapt -m +experiment=s2_scratch_image
"$PY" -m vint_adapt -m +experiment=s2_short
"$PY" -m vint_adapt -m +experiment=s2_references

# session 3: 50-episode re-evaluations of the models above (the table keeps, per model, the evaluation with the
# most episodes); whole-model adaptation at other lrs, image fine-tuning, the routing baseline, and equal compute
# instead of equal steps (the frozen-backbone adapter for 4,000 steps)
"$PY" -m vint_adapt -m +experiment=s3_eval50
"$PY" -m vint_adapt -m +experiment=s3_gps_adapt_alr
"$PY" -m vint_adapt -m +experiment=s3_gps_adapt_lr5e-4
"$PY" -m vint_adapt -m +experiment=s3_image_finetune
"$PY" -m vint_adapt -m +experiment=s3_scratch_command
"$PY" -m vint_adapt -m +experiment=s3_gps_frozen_4000steps
mkdir -p results
"$PY" -m vint_adapt.results outputs/study2 outputs/study2_short outputs/study3 --out results/table.csv --plot --notebook

# session 4: a backbone pretrained with colour augmentation, the same adaptation recipes on it, both backbones
# driven zero-shot with image goals (30 episodes), and seeds 1 and 2 of the routing and image rows (plain
# backbone) and of their scratch baselines
"$PY" -m vint_adapt -m +experiment=s4_pretrain_cj
"$PY" -m vint_adapt -m +experiment=s4_gps_frozen_cj
"$PY" -m vint_adapt -m +experiment=s4_gps_adapt_cj_lr5e-4
"$PY" -m vint_adapt -m +experiment=s4_command_frozen_cj
"$PY" -m vint_adapt -m +experiment=s4_frozen_encoder_cj
"$PY" -m vint_adapt -m +experiment=s4_zero_shot
"$PY" -m vint_adapt -m +experiment=s4_command_frozen_seeds
"$PY" -m vint_adapt -m +experiment=s4_frozen_encoder_seeds
"$PY" -m vint_adapt -m +experiment=s4_scratch_command_seeds
"$PY" -m vint_adapt -m +experiment=s4_scratch_image_seeds
"$PY" -m vint_adapt -m +experiment=s4_image_finetune_cj
"$PY" -m vint_adapt -m +experiment=s4_gps_frozen_cj_4000steps
"$PY" -m vint_adapt.results outputs/study2 outputs/study2_short outputs/study3 outputs/study4 --out results/table.csv --plot --notebook

# session 5: the frozen-backbone GPS adapter at lr 3e-3 (seeds 0-4) and seed 2 of its 4,000-step row; linear
# probing then fine-tuning (optim.adapter_only_steps) of the whole model; 1 and 4 target trajectories
# (data.hours 0.01 / 0.06) for scratch and the frozen-backbone adapter; the routing adapter at lr 3e-3 and ViNT-FE
# at lr 5e-4. From this session on, optim.warmup_epochs counts the loader's batches (earlier 800-step runs had 0
# warmup steps, now ~10).
"$PY" -m vint_adapt -m +experiment=s5_gps_frozen_lr3e-3
"$PY" -m vint_adapt -m +experiment=s5_gps_frozen_4000steps
"$PY" -m vint_adapt -m +experiment=s5_gps_lpft
"$PY" -m vint_adapt -m +experiment=s5_gps_lpft_4traj
"$PY" -m vint_adapt -m +experiment=s5_gps_lpft_cj
"$PY" -m vint_adapt -m +experiment=s5_scratch_gps_1traj
"$PY" -m vint_adapt -m +experiment=s5_gps_frozen_lr3e-3_1traj
"$PY" -m vint_adapt -m +experiment=s5_gps_frozen_lr3e-3_4traj
"$PY" -m vint_adapt -m +experiment=s5_command_frozen_lr3e-3
"$PY" -m vint_adapt -m +experiment=s5_frozen_encoder_lr5e-4
"$PY" -m vint_adapt -m +experiment=s5_scratch_gps_4traj
"$PY" -m vint_adapt -m +experiment=s5_scratch_gps
"$PY" -m vint_adapt.results outputs/study2 outputs/study2_short outputs/study3 outputs/study4 outputs/study5 --out results/table.csv --plot --notebook

# session 6 (issue 16): where the lane is lost; every setting chosen on the `val` town, `test` evaluated once
"$PY" -m vint_adapt -m +experiment=s6_scratch_gps
"$PY" -m vint_adapt -m +experiment=s6_scratch_forward
"$PY" -m vint_adapt -m +experiment=s6_scratch_routing_image
"$PY" -m vint_adapt -m +experiment=s6_val_references
"$PY" -m vint_adapt -m +experiment=s6_val_models
"$PY" -m vint_adapt -m +experiment=s6_val_cruise_goals
"$PY" -m vint_adapt -m +experiment=s6_val_settings
"$PY" -m vint_adapt -m +experiment=s6_test
"$PY" -m vint_adapt -m +experiment=s6_test_references
"$PY" -m vint_adapt.results outputs/s6 --out results/table_session6.csv

# session 15 (issues 16, 18): GPS goals 0.75-1.25 s ahead, given 1.0 s ahead (chosen on val, see results/README.md);
# the session-14 recipe as the reference, scratch on 1 and 4 target trajectories, all once in the test town
"$PY" -m vint_adapt -m +experiment=s15_test_gps
"$PY" -m vint_adapt -m +experiment=s15_test_gps task=scratch data.hours=0.06 seed=0
"$PY" -m vint_adapt -m +experiment=s14_test_gps hydra.sweep.dir=outputs/s15/test
"$PY" -m vint_adapt -m +experiment=s12_test_gps task=scratch data.hours=0.01 seed=0,1 hydra.sweep.dir=outputs/s15/test
for s in 0 1; do
  "$PY" -m vint_adapt task=evaluate env=test eval.episodes=50 checkpoint=outputs/s15/test/scratch_h0.01_s$s/model.pt \
    eval.goal_horizon_s=1.0 hydra.run.dir=outputs/s15/test_lead1.0/scratch_h0.01_s$s
done
"$PY" -m vint_adapt.results outputs/s15/test_gps outputs/s15/test outputs/s15/test_lead1.0 --out results/table_session15.csv

# session 16 (issues 16, 18): GPS goals 0.5-1.0 s ahead, given 0.75 s ahead; scratch with left-right mirroring
# (both chosen on val: outputs/s16/val, commands in results/README.md), each final model once in the test town
"$PY" -m vint_adapt -m +experiment=s16_test_gps
for s in 0 1 2; do
  "$PY" -m vint_adapt +experiment=s16_test_gps task=scratch data.mirror=0.5 data.hours=0.06 seed=$s \
    hydra.run.dir=outputs/s16/test_gps/scratch_mirror_h0.06_s$s
done
"$PY" -m vint_adapt.results outputs/s16/test_gps --out results/table_session16.csv

# session 17 (issues 16, 18): the routing recipe and the image recipe chosen on val (outputs/s17/val, commands in
# results/README.md), 4 target trajectories, each final model once in the test town
"$PY" -m vint_adapt -m +experiment=s17_test_routing_image
for s in 0 1 2; do
  "$PY" -m vint_adapt +experiment=s17_test_routing_image task=image_finetune data.hours=0.06 data.max_dist_cat=8 \
    data.max_action_distance=5 eval.goal_horizon_s=0.75 seed=$s hydra.run.dir=outputs/s17/test/image_finetune_act1-4_h0.06_s$s
done
"$PY" -m vint_adapt.results outputs/s17/test --out results/table_session17.csv

# session 18 (issue 16): where the lane is lost. The offset probe of the final models above in val and test (writes
# outputs/s18/offset_probe_{val,test}.{json,png}, committed as results/offset_probe_session18_*), the val town
# drawn in source looks, and the three routing val runs (results/table_session18_val.csv)
bash results/session18/probe_all.sh
bash results/session18/look_from.sh
for args in "cfe_heading_h0.06_s0 +task.goal_options.rule=heading" "cfe_hd0.5_h0.06_s0 data.history_dropout=0.5" \
    "cfe_heading_hd0.5_h0.06_s0 +task.goal_options.rule=heading data.history_dropout=0.5"; do
  set -- $args
  name=$1; shift
  "$PY" -m vint_adapt +study=s8_adapt seed=0 task=command_frozen_encoder data.hours=0.06 "$@" hydra.run.dir=outputs/s18/val/$name
done
# issue 20: GNM pretrained by the shipped backbone's recipe, and its first row (the GPS recipe, val)
"$PY" -m vint_adapt -m +experiment=s18_pretrain_gnm
GNM="backbone.arch=gnm backbone.obs_encoding_size=1024 backbone.checkpoint=outputs/s18/pretrain_gnm/model.pt task.family=GNM"
"$PY" -m vint_adapt +study=s8_adapt seed=0 task=gps_frozen_encoder data.hours=0.06 $GNM hydra.run.dir=outputs/s18/val/gnm_gfe_h0.06_s0
"$PY" -m vint_adapt.results outputs/s18/val --out results/table_session18_val.csv

# session 19 (issue 20): the GNM GPS rows in the test town (1 and 4 target trajectories, seeds 0-2)
"$PY" -m vint_adapt -m +experiment=s19_test_gnm
"$PY" -m vint_adapt.results outputs/s19/test_gnm --out results/table_session19.csv
# session 19 (issue 18): look-robust continued pretraining, two stages, and the first stage's val rows against the
# shipped backbone (probe, zero-shot, routing, GPS, images; results/table_session19_val.csv with the GNM val rows)
# (both from session 19's shipped vint_source40, restored from git history; the first stage is vint_source80)
mkdir -p outputs/s20 && git show 95c4123:vint_adapt/weights/vint_source40.pt > outputs/s20/vint_source40.pt
"$PY" -m vint_adapt -m +experiment=s19_pretrain_bright backbone.checkpoint=outputs/s20/vint_source40.pt
"$PY" -m vint_adapt -m +experiment=s19_pretrain_tinted
bash results/session19/val_rows.sh
# session 19 (issue 19): navigation on val with the session-17 image model
bash results/session19/nav_val.sh

# session 20 (issue 18): the first stage above exported as the shipped backbone (vint_adapt/weights/vint_source80,
# python -m vint_adapt.backbones export, its record has the command), then its test rows: zero-shot (and the
# replaced vint_source40 on the same episodes), routing, GPS and images with 4 target trajectories, seeds 0-2
bash results/session20/test_rows.sh

# session 21 (issue 18): scratch in the test town next to session 20's rows (routing and images, 4 target
# trajectories), seeds 0-2
bash results/session21/test_rows.sh
bash results/session21/val_rows.sh
# session 21 (issue 19): the chain at the policy's goal spacing on val, and the localisation replay (belief filter)
bash results/session21/nav_val.sh

# session 22 (issue 18): the 1-target-trajectory points in the test town, recipe against scratch (routing, images)
bash results/session22/test_1traj.sh
# session 22 (issue 19): the image recipe with cross-drive goals on val, its baseline, and their localisation replay
bash results/session22/xdrive_val.sh

# session 23 (issue 18): a whole-model routing recipe at 1 target trajectory chosen on val (command_adapt against
# command_frozen_encoder, seeds 0-1), then its test rows (seeds 0-2, against session 22's 1-trajectory scratch)
bash results/session23/routing_1traj_val.sh
"$PY" -m vint_adapt -m +experiment=s23_test_1traj_routing

# sessions 23-24 (issue 19): the shipped backbone pretrained on with cross-drive goals, and both distance heads in
# the val localisation replay on the shipped backbone's val map
bash results/session24/xdrive_pretrain.sh
# session 24 (issue 20): the SimCLR encoder and its test rows (images, routing, GPS; 4 target trajectories; seed 0
# in session 24, seeds 0-2 on the encoder trained again in session 27)
bash results/session24/simclr_rows.sh

# session 25 (issue 18): the 16- and 2-target-trajectory points in the test town (at 16, scratch next to the shipped
# backbone's image and routing recipes; at 2, the frozen-encoder routing and GPS recipes)
bash results/session25/test_rows.sh
# session 25 (issue 20), run in sessions 26 and 27: GNM's routing and image rows in the test town, seeds 0-2 (GNM
# pretrained again as in session 18: ~80 min on both cores of the older 2-core machines, ~30 min on session 27's)
bash results/session25/gnm_rows.sh
# session 26 (issue 18): the image-goal point at 2 target trajectories (scratch and image_finetune), then the
# shipped study with every test row on the shipped backbone
bash results/session26/test_rows.sh
bash results/session26/shipped_study.sh

# session 27 (issue 20): the GNM GPS rows again on the GNM backbone gnm_rows.sh trained (all GNM rows on one backbone)
"$PY" -m vint_adapt -m +experiment=s19_test_gnm task.skip_done=true
"$PY" -m vint_adapt.results outputs/s19/test_gnm --out results/table_session19.csv
# session 27 (issue 18): the ViNT-FE and LoRA image recipes' learning rate chosen on val
"$PY" -m vint_adapt -m +experiment=s27_val_fe_lora
"$PY" -m vint_adapt.results outputs/s27/val --out results/table_session27_val.csv
# then their test rows (4 target trajectories, seeds 0-2) at the chosen rate
"$PY" -m vint_adapt -m +experiment=s27_test_fe_lora
"$PY" -m vint_adapt.results outputs/s27/test --out results/table_session27.csv
# session 27 (issue 19): exploring towards the goal's position on val (task=explore) against the far goal image
bash results/session27/explore_val.sh
# and with an image model (session 20's image_finetune seed 0, trained again): the map navigated with the head, the
# pixels and the pose localising, exploration, and the far goal image
"$PY" -m vint_adapt -m +experiment=s20_test_image seed=0 task.skip_done=true
bash results/session27/nav_val.sh

# session 28 (issues 18, 19): data.lateral_shift for image goals chosen on val (seeds 0-1, then p = 1 and 2 m at
# seed 0; the offset probe of the seed-0 pair)
bash results/session28/val_rows.sh
# and for the whole-model routing recipe (seed 0)
"$PY" -m vint_adapt -m +experiment=s28_val_routing_shift
"$PY" -m vint_adapt.results outputs/s28/val --out results/table_session28_val.csv
# then the test rows, 4 target trajectories: image_finetune and scratch with the shift (seeds 0-2), command_adapt
# and scratch routing with it (seeds 0-2)
"$PY" -m vint_adapt -m +experiment=s28_test_image_shift
"$PY" -m vint_adapt -m +experiment=s28_test_routing_shift
"$PY" -m vint_adapt.results outputs/s28/test --out results/table_session28.csv
# and the shifted image model (val run, seed 0) over the val town's 300 m routes
bash results/session28/nav_val.sh

# session 29 (issue 18): the lateral shift's return quicker (tau 0.3 s, seeds 0-1; 0.2 s at seed 0), the heading
# shift (seeds 0-1), for the image recipe on val
"$PY" -m vint_adapt -m +experiment=s29_val_image_recovery seed=0,1
"$PY" -m vint_adapt -m +experiment=s29_val_image_recovery data.lateral_shift_recovery_s=0.2
"$PY" -m vint_adapt -m +experiment=s29_val_image_heading
# the controller's look-ahead on val (session 28's shifted image model, evaluation only)
bash results/session29/val_lookahead.sh
# the continued pretraining with the shift (3 families, 3,000 steps) and its val rows against the shipped backbone
# (then vint_source80, restored from git history: today's default is what this lineage made)
mkdir -p outputs/s29 && git show e824cf2:vint_adapt/weights/vint_source80.pt > outputs/s29/vint_source80.pt
"$PY" -m vint_adapt -m +experiment=s29_pretrain_shift backbone.checkpoint=outputs/s29/vint_source80.pt
bash results/session29/val_backbone.sh
# routing (command_adapt + shift) with the quicker return, seed 0
"$PY" -m vint_adapt -m +experiment=s28_val_routing_shift data.lateral_shift=0.5 data.lateral_shift_recovery_s=0.3 \
  hydra.sweep.dir=outputs/s29/val hydra.sweep.subdir=command_adapt_shift0.5_tau0.3_h0.06_s0
"$PY" -m vint_adapt.results outputs/s29/val --out results/table_session29_val.csv
# then the test rows of the quicker return: image_finetune and scratch (seeds 0-2)
"$PY" -m vint_adapt -m +experiment=s29_test_image_tau
"$PY" -m vint_adapt.results outputs/s29/test --out results/table_session29.csv
# session 30 (issue 18): the 1-trajectory image rows with the shift and its quicker return, once in the test town
"$PY" -m vint_adapt -m +experiment=s30_test_1traj_image_tau
"$PY" -m vint_adapt.results outputs/s30/test --out results/table_session30.csv
bash results/session26/shipped_study.sh
# on val: the image and routing recipes at 1,600 steps, the controller's curve speed, the continued pretraining with
# the quicker return (zero-shot)
"$PY" -m vint_adapt -m +experiment=s30_val_image_steps
"$PY" -m vint_adapt -m +experiment=s30_val_routing_steps
bash results/session30/val_controller.sh
"$PY" -m vint_adapt -m +experiment=s30_pretrain_shift_tau
bash results/session30/val_backbone.sh
"$PY" -m vint_adapt.results outputs/s30/val --out results/table_session30_val.csv
# issue 19: the session-29 image model over the val town's >= 300 m routes (chain, maps of drives, direct), the
# lane map with each localiser, with and without graph.follow_plan; then the test town once
MODEL=outputs/s29/val/image_finetune_act1-4_shift0.5_tau0.3_h0.06_s0/model.pt NAME=s29tau bash results/session28/nav_val.sh
bash results/session30/nav_lanes_val.sh
bash results/session30/nav_test.sh
bash results/session30/nav_table.sh

# session 31 (issue 18): session 30's zero-shot candidate adapted on val (images seeds 0-1, routing, GPS; zero-shot
# at the 0.75 s goal lead), exported as the shipped backbone vint_source120, and its test rows (images, routing,
# GPS; 4 target trajectories, seeds 0-2; scratch's are sessions 16, 28 and 29's, which no backbone changes)
bash results/session31/val_backbone.sh
bash results/session31/ship.sh
"$PY" -m vint_adapt -m +experiment=s31_test_source120_image
"$PY" -m vint_adapt -m +experiment=s31_test_source120_routing
"$PY" -m vint_adapt -m +experiment=s31_test_source120_gps
# the shipped fp16 file zero-shot on the episodes of session 30's test row of the fp32 model it was exported from
"$PY" -m vint_adapt task=evaluate checkpoint=vint_adapt/weights/vint_source120.pt env=test eval.episodes=50 \
  logger.wandb=false hydra.run.dir=outputs/s31/test/zero_shot_vint_source120
"$PY" -m vint_adapt.results outputs/s31/test --out results/table_session31.csv
# routing at 1,600 steps on vint_source120 (val, seed 0), against the 800-step val row above
"$PY" -m vint_adapt -m +experiment=s30_val_routing_steps backbone.checkpoint=vint_adapt/weights/vint_source120.pt \
  hydra.sweep.dir=outputs/s31/val hydra.sweep.subdir=source120_command_adapt_shift0.5_steps1600_h0.06_s0
"$PY" -m vint_adapt.results outputs/s31/val --out results/table_session31_val.csv
bash results/session26/shipped_study.sh
# issue 19: belief tracking and the goal found by its pixels on the val lane map; the vint_source120 image model on
# val (chain, lane map); then its test-row model in the test town once
bash results/session31/nav_val.sh
bash results/session31/nav_val_source120.sh
MODEL=outputs/s31/test/source120_image_finetune_image_act1-4_shift0.5_tau0.3_h0.06_s0/model.pt NAME=source120 \
  OUT=outputs/s31/nav_test bash results/session30/nav_test.sh
bash results/session30/nav_table.sh results/table_session31_nav.csv "outputs/s31/nav_val/*" "outputs/s31/nav_test/*"

# session 32 (issue 18): a third shifted stage on the same 120 towns, and the second stage on 240 towns instead,
# zero-shot on val (with the mean of the second and third stages' weights), the 240-town one then on test once; routing with the 0.3 s return on val
# (seeds 0-1, and the default's seed 1); routing with 1 target trajectory and the shift on test (vint_source120 and
# scratch, seeds 0-2)
"$PY" -m vint_adapt -m +experiment=s32_pretrain_shift3
"$PY" -m vint_adapt -m +experiment=s32_pretrain_shift_towns240
bash results/session32/val_backbone.sh
bash results/session32/val_adapted.sh  # the 240-town candidate adapted on val (images, GPS, routing; seed 0)
"$PY" -m vint_adapt -m +experiment=s32_val_routing_tau
"$PY" -m vint_adapt -m +experiment=s32_val_routing_tau seed=1 data.lateral_shift_recovery_s=0.5,0.3
"$PY" -m vint_adapt.results outputs/s32/val --out results/table_session32_val.csv
"$PY" -m vint_adapt -m +experiment=s32_test_1traj_routing_shift
"$PY" -m vint_adapt.results outputs/s32/test --out results/table_session32.csv
bash results/session26/shipped_study.sh
# issue 19: belief tracking that follows the plan (graph.belief_plan_share 0.9 and 0.6) on the val lane map
bash results/session32/nav_val.sh
bash results/session30/nav_table.sh results/table_session32_nav.csv "outputs/s32/nav_val/*"

# session 33 (issue 18): the 240-town stage shipped as vint_source240 (chosen on val: zero-shot 0.606 -> 0.857,
# images level over seeds 0-1, routing 0.901 -> 0.964, GPS level; the image row's seed 1 is in val_adapted.sh above)
# and its test rows (images, routing, GPS; 4 target trajectories, seeds 0-2; scratch's need no new rows), with the
# shipped fp16 file zero-shot, and routing with 1 target trajectory on it; a fourth shifted stage on 360 towns,
# zero-shot on val
bash results/session33/ship.sh
"$PY" -m vint_adapt -m +experiment=s33_test_source240_image
"$PY" -m vint_adapt -m +experiment=s33_test_source240_routing
"$PY" -m vint_adapt -m +experiment=s33_test_source240_gps
"$PY" -m vint_adapt -m +experiment=s33_test_1traj_routing_source240
# the shipped fp16 file zero-shot on the episodes of session 32's test row of the fp32 model it was exported from
"$PY" -m vint_adapt task=evaluate checkpoint=vint_adapt/weights/vint_source240.pt env=test eval.episodes=50 \
  logger.wandb=false hydra.run.dir=outputs/s33/test/zero_shot_vint_source240
"$PY" -m vint_adapt.results outputs/s33/test --out results/table_session33.csv
bash results/session26/shipped_study.sh
# issue 19: the vint_source240 image model (val) over the val town's >= 300 m routes (the chain by the pose, the
# head's window and belief, the pixels; the lane map; the far goal image); then its test-row model in the test
# town once
bash results/session33/nav_val_source240.sh
bash results/session33/nav_test.sh
bash results/session30/nav_table.sh results/table_session33_nav.csv "outputs/s33/nav_val/*" "outputs/s33/nav_test/*"
"$PY" -m vint_adapt -m +experiment=s33_pretrain_shift_towns360

# session 34 (issue 18): the 360-town stage on val (zero-shot 0.857 -> 0.931; adapted images, GPS, routing; not
# shipped: routing 0.953 -> 0.918 over seeds 0-1); the controller's temporal ensembling (+eval_probe=waypoint_ensemble5)
# chosen on vint_source240's val models, then on its test rows and their scratch rows once (evaluation only)
bash results/session34/val_backbone.sh
bash results/session34/val_ensemble.sh
"$PY" -m vint_adapt.results outputs/s34/val outputs/s34/val_ensemble --out results/table_session34_val.csv
bash results/session34/test_ensemble.sh
# issue 19: the chain localised by the policy's own frame tokens (graph.localize=features), and the head's belief
# filter with 8 / 4 candidates or every 2nd step, for speed (val)
bash results/session34/nav_val_features.sh
bash results/session30/nav_table.sh results/table_session34_nav.csv "outputs/s34/nav_val/*"

# session 35 (issue 18): the study on the shipped vint_source240 at 1 / 2 / 16 target trajectories (images, GPS,
# routing; 4 are session 33's), scratch GPS at 1, ViNT-FE and LoRA image rows, seed-major; then the study table
"$PY" -m vint_adapt -m +experiment=s35_test_source240_gps_points
"$PY" -m vint_adapt -m +experiment=s35_test_source240_image_points
"$PY" -m vint_adapt -m +experiment=s35_test_source240_routing_points
"$PY" -m vint_adapt -m +experiment=s35_test_scratch_gps_1traj
"$PY" -m vint_adapt -m +experiment=s35_test_source240_fe_lora
"$PY" -m vint_adapt.results outputs/s35/test --out results/table_session35.csv
bash results/session26/shipped_study.sh
# in-lane on val: 300 fine-tuning steps instead of 800 (images), then the diagnostics (a two-seed weight soup,
# waypoint speed, the oracle and the autopilot) and the val table; the 300-step image rows once on test
bash results/session35/val_steps.sh
bash results/session35/val_probes.sh
"$PY" -m vint_adapt -m +experiment=s35_test_source240_image_steps300
"$PY" -m vint_adapt.results outputs/s35/test --out results/table_session35.csv
