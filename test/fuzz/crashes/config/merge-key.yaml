b: &b {kp: 1}
control:
  tpc:
    x:
      <<: *b
