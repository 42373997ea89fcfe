control:
  nmpc:
    steps: 20
    steps: 30
