# @package _global_
# The graph agent without one addition: no detour candidates beside path edges that cost more than r̂.
agent:
  name: graph-no_shortcut_detours
  additions:
    shortcuts:
      detours: false
