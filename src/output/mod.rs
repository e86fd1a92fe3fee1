//! Results folder: loads.csv, summary.json, floes.csv, VTK frames. SKELETON.
