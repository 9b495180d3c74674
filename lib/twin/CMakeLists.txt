# twin: the closed loop (operator host, both edge switches, the links, the robot host) as one
# discrete-event run over the reference model. Uses analyze (report formatting), synth
# (operator trace, contact model), model, table, wire, base.
edgep4_stage(twin USES edgep4_analyze edgep4_synth edgep4_model edgep4_table edgep4_wire edgep4_base)
