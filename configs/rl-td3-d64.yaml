# TD3 with the attention extractor at d = 64 / 4 heads / FFN 256 instead of the paper's 128 / 8 / 512:
# one gradient step of batch 256 per decision through four to five extractor passes costs about
# 0.4 s at d = 64 on the 2-core machine (a run of the default budget: 2.5-3 h, against 6 h at 128).
# The shipped TD3 policy (models/rl/td3.*) was trained with these settings (given as --set
# flags; the merged config.yaml is the same as with this file): configs/paper-seed1.yaml uses it.
# interplay config train-rl lists every key.
td3:
  extractor: {d_model: 64, heads: 4, ffn: 256}
