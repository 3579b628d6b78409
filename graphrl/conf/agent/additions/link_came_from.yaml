# A new node also links to and from the node it was reached from, however far
# (docs/additions.md).
link_came_from: {}
