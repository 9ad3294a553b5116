# expect: segment_shape.yaml:7: segments[0]: a segment is one key (its kind), got 2: glide, ascent
# expect: segment_shape.yaml:8: segments[1].dive: unknown segment kind
# expect: segment_shape.yaml:4: name: missing (required)
water_depth: 10.0
limits: {max_depth: 9.0, mission_timeout: 1200}
segments:
  - {glide: {}, ascent: {}}
  - dive: {}
