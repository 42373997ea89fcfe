# The paper's experiment with TPC (Figs. 8 right, 10): K_P,x = 2, K_I,x = 0.001,
# K_P,y = 3, K_I,y = 0.001 (the defaults of control.tpc).
control:
  tpc:
    enabled: true
