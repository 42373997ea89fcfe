control:
  "": 1
