"""The checks shared by the tests that apply a partition at the kernel level
(netns_partition.sh: the switch; containers/scheduled_partition.sh: each container).

Checks: a callable check(cond, what) that prints each verdict and keeps whether all held (.ok).
check_counters: the nftables counters of the fault read when its rules went in, when they came
out (and just after: `cross_after`, `drop_after`, the same readings where no later one exists)
and at the end: packets crossed the cut before the window, none were dropped before it, those of
the window were dropped, none after it, and packets crossed again.
window_links(network, group, fault) reads network.json's per-link windows of fault `fault` and
returns (cut, inside): (from, to, sent, delivered) of each directed vehicle link across the cut
and inside a group (`group`: vehicle id -> group number), printed for the log.
check_links: per link, at least `min_sent` samples in the window; across the cut at most
`max_cut_share` of them delivered, inside a group at least 90%."""


class Checks:
    def __init__(self):
        self.ok = True

    def __call__(self, cond, what):
        print(("ok   " if cond else "FAIL ") + what)
        self.ok = self.ok and cond


def check_counters(check, pairs, cross_on, drop_on, cross_off, drop_off, cross_after, drop_after,
                   cross_end, drop_end):
    check(pairs == 8, "8 directed pairs across the cut")
    check(cross_on > 0, "packets crossed the cut before the window (discovery, data)")
    check(drop_on == 0, "nothing dropped before the window")
    # The counters are read just before the rules go in and just after they come out: the few
    # packets between a reading and the rule change passed.
    check(drop_off > 0 and drop_off >= 0.9 * (cross_off - cross_on),
          "the cross-cut packets of the window dropped")
    check(drop_end == drop_after, "nothing dropped after the window")
    check(cross_end > cross_after, "packets crossed the cut again after the window")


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


def check_links(check, cut, inside, min_sent, max_cut_share):
    check(bool(cut) and bool(inside), "per-link window counts present")
    check(all(sent >= min_sent and dlv <= max_cut_share * sent for _, _, sent, dlv in cut),
          "across the cut: not delivered")
    check(all(sent >= min_sent and dlv >= 0.9 * sent for _, _, sent, dlv in inside),
          "inside a group: delivered")
