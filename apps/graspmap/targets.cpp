#include "targets.hpp"

#include <CLI/CLI.hpp>

#include "graspmap/core/memory_budget.hpp"
#include "cli_values.hpp"

namespace graspmap::app {

void add_reader_flags(CLI::App* c, RunOptions& o) {
  c->add_option("--voxels", o.voxels, "voxels along the longest side, instead of --leaf (mesh and cloud readers)")
      ->transform(whole_number("--voxels", 1, UINT32_MAX));
  c->add_option("--units", o.units, "units of the input file: m, cm, mm, um, km, in, ft (mesh and cloud readers)");
  c->add_option("--scale", o.scale, "scale factor applied after --units (mesh and cloud readers)")
      ->transform(real_number("--scale", Sign::Positive));
  c->add_option("--transform", o.transform,
                "affine map applied after units and scale: 3 numbers (translation) or 12/16 (row-major 3x4/4x4)");
  c->add_flag("--register", o.register_views, "align several cloud targets (--target, or voxelize inputs) to the first by ICP");
  c->add_option("--reader-option", o.reader_options,
                "extra reader option KEY=VALUE (repeatable), e.g. roi=X0,Y0,Z0,X1,Y1,Z1 sor_k=30 range=0,2");
}

void add_layout_flags(CLI::App* c, std::string& layout, uint64_t& max_memory) {
  c->add_option("--layout", layout,
                "grid layout: dense (bit-packed box), sparse (only the 64x8x8 bricks holding voxels) or auto "
                "(dense when it fits --max-memory, else sparse); the maps are identical")
      ->transform(one_of("--layout", layout_choices()))
      ->capture_default_str();
  c->add_option_function<std::string>(
       "--max-memory", [&max_memory](const std::string& v) { max_memory = parse_bytes(v); },
       "memory budget in bytes, K/M/G/T suffixes (512M, 4G); default: the memory available now")
      ->transform(byte_size("--max-memory"));
}

}  // namespace graspmap::app
