control:
  nmpc:
    {x: 1}: 2
