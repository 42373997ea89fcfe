control:
  nmpc:
    feedforward_velocity: 3
