// Checksums (p4/, hand-written). Received checksums are not verified: the reference model
// does not verify them either, and a switch that dropped frames on a bad IPv4 checksum
// would differ from it. The IPv4 header checksum is recomputed only for frames the
// program rewrote (telemetry added, lengths changed); every other frame leaves as it came.
// The UDP checksum of a rewritten frame is set to 0 in egress ("not computed", RFC 768).

control verify_checksums(inout headers_t hdr, inout metadata meta) {
    apply { }
}

control compute_checksums(inout headers_t hdr, inout metadata meta) {
    apply {
        update_checksum(
            meta.edge.rewritten == 1,
            { hdr.ipv4.version, hdr.ipv4.ihl, hdr.ipv4.dscp, hdr.ipv4.ecn,
              hdr.ipv4.total_len, hdr.ipv4.identification,
              hdr.ipv4.flag_reserved, hdr.ipv4.flag_df, hdr.ipv4.flag_mf, hdr.ipv4.frag_offset,
              hdr.ipv4.ttl, hdr.ipv4.protocol, hdr.ipv4.src_addr, hdr.ipv4.dst_addr },
            hdr.ipv4.hdr_checksum,
            HashAlgorithm.csum16);
    }
}
