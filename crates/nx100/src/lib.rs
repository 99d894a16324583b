//! Yaskawa High-Speed Ethernet Server (HSES) protocol: codec, client and emulated controller (not yet built; see issue 6).
