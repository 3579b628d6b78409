# @package _global_
# The graph agent without one addition: shortcut chords on a straight final leg run to
# p_{i+2}, not to the nearest goal state in the box.
agent:
  name: graph-no_shortcut_goal_chord
  additions:
    shortcuts:
      goal_chord: never
