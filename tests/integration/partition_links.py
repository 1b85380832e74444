"""Per-link counts of a partition's window, for the tests that apply it at the kernel level
(netns_partition.sh: the switch; containers/scheduled_partition.sh: each container).

window_links(network, group, fault) reads network.json's per-link windows of fault `fault` and
returns (cut, inside): (from, to, sent, delivered) of each directed vehicle link across the cut
and inside a group (`group`: vehicle id -> group number), printed for the log."""


def window_links(network, group, fault=0):
    cut, inside = [], []
    for p in network["processes"]:
        for link in p["links"]:
            if not (isinstance(link["from"], int) and isinstance(p["id"], int)):
                continue
            w = [x for x in link.get("windows", []) if x["fault"] == fault]
            if not w:
                continue
            rec = (link["from"], p["id"], w[0]["sent"], w[0]["delivered"])
            (cut if group[link["from"]] != group[p["id"]] else inside).append(rec)
    print("across the cut (from, to, sent, delivered):", cut)
    print("inside a group:", inside)
    return cut, inside
