# @package _global_
# Continued pretraining with the lateral shift (issue 18, zero-shot): the shipped backbone trained on, with the
# same objective, on all three generated families (task=pretrain_tinted's 15 h of driving), each training
# window's car moved sideways with probability 0.5 (data.lateral_shift; vint_adapt/data/lateral_shift.py) and
# its labels steering it back. Why: adapted on the target town the shift lifted image goals 0.56 -> 0.78 on
# test (session 28) by teaching the policy to read its lane offset from the camera; zero-shot, the backbone
# reads it weakly (val offset slope -0.10 against the autopilot's -0.72). Runs of 8 windows share one shift,
# so their frames are still encoded once (data.window_group). 3,000 AdamW steps, peak lr 1e-4, as the
# earlier continued stages. Resume an interrupted run with the same command and task.resume=auto. The shipped
# vint_source240 is three such stages on vint_source80 (sessions 29, 30 and 32, the last on data.towns=
# [generated:0-79, bright:0-79, tinted:0-79], twice the towns: +experiment=s32_pretrain_shift_towns240).
defaults:
  - pretrain_tinted
  - _self_
task:
  name: pretrain_shift
  label: Pretraining, continued with the lateral shift (${task.goal} goals)
data:
  lateral_shift: 0.5
