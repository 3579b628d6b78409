# @package _global_
# The graph agent without one addition: the shortcuts keep their spacing after the schedules end.
agent:
  name: graph-no_shortcut_final_spacing
  additions:
    shortcuts:
      final_spacing: null
