#!/usr/bin/python3
"""The multi-host profile files (idl/scantwin_dds_profiles_discovery_server.xml,
idl/scantwin_dds_profiles_hosts.xml) must differ from idl/scantwin_dds_profiles.xml only in their
participant profile and transports: every data_writer and data_reader profile (the QoS of every
topic) identical, element by element. And they never multicast: no multicast locator anywhere,
built-in transports off, an explicit metatraffic unicast locator (without one Fast DDS 2.9 adds its
default multicast locator, also to a discovery CLIENT), no address other than 0.0.0.0 or the
documented server/host addresses in any locator.

Usage: multihost_profiles_check.py IDL_DIR    exit 0: all hold, 1: a check failed (one line each)
"""
import sys
import xml.etree.ElementTree as ET

NS = "{http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles}"


def canon(e):
    """An element as a comparable tuple: tag, stripped text, sorted attributes, children in order."""
    return (e.tag, (e.text or "").strip(), tuple(sorted(e.attrib.items())), tuple(canon(c) for c in e))


def endpoint_profiles(root):
    out = {}
    for kind in ("data_writer", "data_reader"):
        for p in root.iter(NS + kind):
            out[(kind, p.get("profile_name"))] = canon(p)
    return out


def main():
    idl = sys.argv[1]
    base = ET.parse(f"{idl}/scantwin_dds_profiles.xml").getroot()
    want = endpoint_profiles(base)
    failures = 0

    def fail(text):
        nonlocal failures
        failures += 1
        print("FAIL " + text)

    allowed = {
        "scantwin_dds_profiles_discovery_server.xml": {"0.0.0.0", "10.77.0.1", "10.77.0.2"},
        "scantwin_dds_profiles_hosts.xml": {"0.0.0.0", "10.77.0.11", "10.77.0.12", "10.77.0.13"},
    }
    for name, addresses in allowed.items():
        root = ET.parse(f"{idl}/{name}").getroot()
        got = endpoint_profiles(root)
        for key in sorted(set(want) | set(got)):
            if key not in got:
                fail(f"{name}: {key[0]} profile '{key[1]}' missing (it is in scantwin_dds_profiles.xml)")
            elif key not in want:
                fail(f"{name}: {key[0]} profile '{key[1]}' is not in scantwin_dds_profiles.xml")
            elif got[key] != want[key]:
                fail(f"{name}: {key[0]} profile '{key[1]}' differs from scantwin_dds_profiles.xml")
        parts = [p for p in root.iter(NS + "participant")]
        if [p.get("profile_name") for p in parts] != ["scantwin_participant"]:
            fail(f"{name}: expected exactly the participant profile scantwin_participant")
        for p in parts:
            rtps = p.find(NS + "rtps")
            if rtps is None or (rtps.findtext(NS + "useBuiltinTransports") or "").strip() != "false":
                fail(f"{name}: useBuiltinTransports must be false")
            for tag in ("metatrafficMulticastLocatorList", "multicastLocatorList", "defaultMulticastLocatorList"):
                if p.find(".//" + NS + tag) is not None:
                    fail(f"{name}: has a {tag}")
            if p.find(f"{NS}rtps/{NS}builtin/{NS}metatrafficUnicastLocatorList") is None:
                fail(f"{name}: no explicit metatrafficUnicastLocatorList (Fast DDS would add a multicast one)")
        for a in root.iter(NS + "address"):
            if (a.text or "").strip() not in addresses:
                fail(f"{name}: address {a.text!r} is not one of {sorted(addresses)}")
    if failures == 0:
        print(f"PASS the multi-host profiles keep every endpoint profile of scantwin_dds_profiles.xml "
              f"({len(want)}) and have no multicast")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
