min_buffer_episodes: 1
steps_per_episode: 2
batch: 4
threads: 1
