# Straight line at full speed, open loop (the spec's default local controller).
defaults:
  - controller_schema

# δ: arrival radius and the edge-replacement distance of Algorithm 1 (line 16). A length
# in the task's state units, so the task chooses it (`task.controller_delta`: 0.005 of the
# puddle worlds' unit box, 0.01 rad on the arm); 0.01 for a task that does not. Always
# below v_max * interval, so the controller never stops an interval early.
delta: ${oc.select:task.controller_delta,0.01}
feedback: false
interval: 0.05        # control interval (s), as in the spec
timeout_factor: 1.5   # give up after 1.5 x planned duration + timeout_extra
timeout_extra: 0.05
