control:
  nmpc:
    jacobian: "ana\nlytic\u0007"
