# expect: not_yaml.yaml:6: (file): not valid YAML: expected ',' or '}'
name: broken
water_depth: 10.0
segments:
  - glide: {yos: 1, top: 2
limits: {}
