# deploy: building, loading, verifying and rolling back a rendered program on a switch
# (Agilio through nfp4build/rtecli, BMv2 through p4c-bm2-ss/simple_switch_CLI), the state
# of what runs where, and `task`, which changes a running switch's tasks. Uses render (task
# re-renders), model, wire, base; the eBPF target loads and attaches with libbpf.
edgep4_stage(deploy USES edgep4_render edgep4_model edgep4_wire edgep4_base PRIVATE_USES PkgConfig::LIBBPF)
