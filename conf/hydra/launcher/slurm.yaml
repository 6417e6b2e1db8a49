# SLURM sweeps through hydra-submitit-launcher: every sweep job is its own SLURM job (one task, one GPU),
# so Lightning never re-launches the sweep inside DDP ranks. Use:
#   python -m vint_adapt -m hydra/launcher=slurm hydra.launcher.partition=<partition> \
#       task=image_finetune,gps_adapt,command_adapt data.hours=0.1,0.5,1 seed=0,1,2
# Everything here is a plain submitit_slurm field and can be overridden the same way
# (hydra.launcher.timeout_min=600, hydra.launcher.account=<account>, hydra.launcher.qos=<qos>, ...).
# submitit's logs and pickles go to <sweep dir>/.submitit/<job id>/; the job folders are the usual
# <sweep dir>/<job num>/ (collect them with python -m vint_adapt.results <sweep dir>).
defaults:
  - submitit_slurm

partition: null        # placeholder: your GPU partition (null = the cluster's default partition)
account: null          # placeholder: the account to charge, where the cluster requires one
qos: null
timeout_min: 240       # wall-clock limit per job [min]; the paper-scale recipes take hours on one GPU
nodes: 1
tasks_per_node: 1      # one task ...
gpus_per_node: 1       # ... per GPU (trainer.devices stays 1)
cpus_per_task: 8       # data loading and the evaluation simulator; raise data.num_workers to match
mem_gb: 32
array_parallelism: 32  # at most this many jobs of the sweep run at once
signal_delay_s: 120    # SIGUSR2 this long before the time limit
# Jobs cut by the time limit are re-queued this many times into the same job folder; with
# task.resume=auto on the command line they continue from their last.ckpt. 0 = no re-queue.
max_num_timeout: 0
setup: null            # shell lines run before the job, e.g. ["module load cuda", "source .venv/bin/activate"]
additional_parameters: {}   # any other sbatch option, e.g. {constraint: a100, mail-type: END}
