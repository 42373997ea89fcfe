control:
  nmpc:
    steps: 2.5
