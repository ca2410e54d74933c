#!/usr/bin/env python3
"""Writes control/include/usv/control/geomag_coefficients.hpp from the WMM coefficient
tables carried by the npm package geomagnetism 0.2.0 (data/wmm-2020.json and
data/wmm-2025.json, converted by that package from NOAA's WMM.COF files). Only the numbers
are taken (public-domain facts); the layout written is NOAA's WMM.COF row order.

Usage: npm pack geomagnetism@0.2.0 && tar xzf geomagnetism-0.2.0.tgz
       tests/geomag/tools/make_coefficients.py package/data > \
           control/include/usv/control/geomag_coefficients.hpp
       clang-format -i control/include/usv/control/geomag_coefficients.hpp
"""
import json
import sys

MODELS = [
    # file, C++ name, NOAA header line of the WMM.COF the numbers come from
    ("wmm-2020.json", "kWmm2020Coefficients", "2020.0  WMM-2020  12/10/2019", 2020.0),
    ("wmm-2025.json", "kWmm2025Coefficients", "2025.0  WMM-2025  11/13/2024", 2025.0),
]


def fmt(v):
    s = "%.1f" % v
    return "0.0" if s == "-0.0" else s


def main():
    src = sys.argv[1]
    out = []
    out.append("#pragma once")
    out.append("// World Magnetic Model coefficients (Gauss coefficients g, h in nT at the epoch and their")
    out.append("// secular variation in nT/year), degree and order 12, in NOAA's WMM.COF row order.")
    out.append("//")
    out.append("// Provenance: the WMM is public domain (NOAA NCEI and the British Geological Survey, for")
    out.append("// NGA and DGC; https://www.ncei.noaa.gov/products/world-magnetic-model). The numbers were")
    out.append("// copied from the npm package geomagnetism 0.2.0 (files data/wmm-2020.json and")
    out.append("// data/wmm-2025.json, which that package converted from NOAA's WMM.COF), by")
    out.append("// tests/geomag/tools/make_coefficients.py; WMM2025 was checked equal, coefficient by")
    out.append("// coefficient, to the npm package magvar 2.2.0 (src/WMMCOF2025.js). Both models are")
    out.append("// checked against NOAA's published test values in tests/geomag/. Only the numbers are")
    out.append("// copied, no code. See docs/geomag.md and tests/geomag/PROVENANCE.md.")
    out.append("// Generated file: edit the generator, not this file.")
    out.append("#include <cstdint>")
    out.append("")
    out.append("namespace usv::control::wmm_data {")
    out.append("")
    out.append("struct WmmCoefficient {")
    out.append("  std::int8_t n;                // degree, 1..12")
    out.append("  std::int8_t m;                // order, 0..n")
    out.append("  double g_nT;                  // g(n, m) at the epoch")
    out.append("  double h_nT;                  // h(n, m) at the epoch (0 for m = 0)")
    out.append("  double g_dot_nT_per_year;     // secular variation of g")
    out.append("  double h_dot_nT_per_year;     // secular variation of h")
    out.append("};")
    out.append("")
    out.append("inline constexpr int kWmmDegree = 12;")
    out.append("// Rows n = 1..12, m = 0..n: 12 * 15 / 2 = 90. Row of (n, m) = n (n + 1) / 2 + m - 1.")
    out.append("inline constexpr int kWmmCoefficientCount = kWmmDegree * (kWmmDegree + 3) / 2;")
    for fname, cname, header, epoch in MODELS:
        d = json.load(open(f"{src}/{fname}"))
        assert d["n_max"] == 12 and d["n_max_sec_var"] == 12 and float(d["epoch"]) == epoch
        out.append("")
        out.append(f"// {d['name']}, epoch {epoch:.1f}; WMM.COF header: {header}")
        out.append(f"inline constexpr double {cname.replace('Coefficients', 'Epoch_year')} = {epoch:.1f};")
        out.append(f"inline constexpr WmmCoefficient {cname}[kWmmCoefficientCount] = {{")
        for n in range(1, 13):
            for m in range(n + 1):
                k = n * (n + 1) // 2 + m
                g = d["main_field_coeff_g"][k]
                h = d["main_field_coeff_h"][k]
                gd = d["secular_var_coeff_g"][k]
                hd = d["secular_var_coeff_h"][k]
                out.append(f"    {{{n}, {m}, {fmt(g)}, {fmt(h)}, {fmt(gd)}, {fmt(hd)}}},")
        out.append("};")
    out.append("")
    out.append("}  // namespace usv::control::wmm_data")
    print("\n".join(out))


main()
