ppo: {n_steps: 32, batch_size: 16, n_epochs: 1, extractor: {d_model: 16, heads: 2, ffn: 32, hidden: 8}}
