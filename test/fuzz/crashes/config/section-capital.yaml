Mission:
  type: square
