#pragma once
// usv-autopilot --scan: who is on the bus, and what each device is.
//
// A ScanSession runs the scan as a device of its own would (ISO 11783-5, as NMEA 2000
// uses it): it sends the global request for the address claims (59904 for 60928) from the
// null address 254, listens to the claims that answer it for kScanClaimDelayUs, then
// claims an address no device was seen holding (the board's preferred address when free)
// with its own NAME (ScanSession::scan_name), is silent for the 250 ms in which a device
// with a lower NAME may contest it, moves to another free address when beaten, defends it
// against higher NAMEs and answers requests for 60928 like any device. From that address
// it asks each device found, at most kQueriesInFlight at a time, for 126996 Product
// Information (ISO request to the device's address), and for 126998 Configuration
// Information once 126996 has been answered or refused, and assembles the fast-packet
// replies. A request not answered within kQueryTimeoutUs is sent again once; a device
// that answers neither is shown as "no answer", one that refuses (ISO Acknowledgement,
// NACK) as "not provided". It sends nothing else, so it is harmless on a live bus: its
// NAME differs from the autopilot's (device class 10 System tools, function 130
// Diagnostic), and the address it takes is one nobody holds.
//
// Three units: BusScan collects (scan_devices.hpp): every claim (address, ISO NAME and its fields,
// which role of the board file trusts it, by address or by NAME), every 126996 / 126998 heard on
// the bus (from any sender, answers to others' requests included), and the AIS frames (from any
// sender: the scan is for finding them) with our own position (the first 129025 seen,
// any sender, is the datum; 129026 the velocity), to list the vessels it tracked, ranked
// as the autopilot ranks them, with range, bearing, CPA, TCPA and the COLREG encounter
// (fw/traffic.hpp).
//
// ScanSession and run_scan are the asking (scan_session.hpp); report_scan renders what was
// collected (scan_report.hpp), a pure function of it.
#include "usv/fw/scan_devices.hpp"
#include "usv/fw/scan_report.hpp"
#include "usv/fw/scan_session.hpp"
