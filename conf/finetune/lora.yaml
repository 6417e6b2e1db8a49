# @package _global_
# finetune=lora: combine LoRA on the backbone with any training recipe (e.g. task=gps_adapt finetune=lora).
task:
  family: ViNT + LoRA
  label: ViNT + LoRA (${task.goal} goals)
lora:
  enabled: true
