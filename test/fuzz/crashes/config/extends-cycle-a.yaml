extends: extends-cycle-b.yaml
