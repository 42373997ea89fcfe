control:
  nmpc:
    steps: 99999999999999999999
