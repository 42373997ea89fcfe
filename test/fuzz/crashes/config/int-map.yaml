control:
  nmpc:
    steps: {a: 1}
