# scantwin_designer_node: the designer node (reassembles scans, designs, publishes filter sets) and the
# design-request client, on the bus interface.
scantwin_library(scantwin_designer_node scantwin_design scantwin_msgs)
