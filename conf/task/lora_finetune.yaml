# @package _global_
# Parameter-efficient fine-tuning: peft LoRA on the Transformer and head layers of the pretrained backbone,
# image goals. Only the adapter is saved (lora_adapter/), plus a merged model.pt.
task:
  name: lora_finetune
  family: ViNT + LoRA
  label: ViNT + LoRA
  kind: train
  goal: image
  init: pretrained
  freeze: []
lora:
  enabled: true
  rank: 8
  alpha: 16
optim:
  lr: 5e-4
  schedule: cosine
  warmup_epochs: 0.5
trainer:
  max_epochs: 3
  limit_val_batches: 10
