extends: extends-self.yaml
