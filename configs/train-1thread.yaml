# The paper's online-learning protocol (configs/train.yaml: every default) with one torch thread for
# the gradient steps, so that trainings share a 2-core machine side by side
# (interplay experiment --jobs 2 or 3). The model does not depend on the thread count (nor on the CPU:
# the one numerics); one thread each is the fastest way to run several trainings on few cores.
# configs/paper-seed1.yaml trains ours and the ablations with it.
threads: 1
