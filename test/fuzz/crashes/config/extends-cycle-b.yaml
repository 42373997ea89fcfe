extends: extends-cycle-a.yaml
