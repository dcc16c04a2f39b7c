# The paper's online-learning protocol (configs/train.yaml: every default) with one torch thread for
# the gradient steps, so that trainings share a 2-core machine side by side
# (interplay experiment --jobs 2 or 3). On AVX-512 machines the model does not depend on the thread count
# (ordered reductions); on the portable kernels it does, and this is the count to reproduce.
# configs/paper-seed1.yaml trains ours and the ablations with it.
threads: 1
