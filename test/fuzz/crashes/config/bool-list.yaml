control:
  nmpc:
    feedforward_input: [true]
