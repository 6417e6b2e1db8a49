# vint_adapt root config. Pick a recipe with task=<name> (conf/task/), a town with env=<name> (conf/env/).
defaults:
  - vint_adapt_schema
  - env: target
  - task: gps_adapt
  - optional finetune: null
  - _self_

hydra:
  run:
    dir: outputs/${task.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
  job_logging:
    handlers:
      file:
        class: vint_adapt.runtime.JobLogFile  # a clear error when the run folder is read-only
