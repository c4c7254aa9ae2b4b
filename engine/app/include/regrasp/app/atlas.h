// `regrasp atlas`: the reconfigurability atlas of one object (docs/batch.md). For every ordered
// pair (i, j), i != j, of the object's edges, the same scene with edge i on the palm at the
// start and edge j at the goal is written to DIR/scenes/<name>-e<i>-to-e<j>.yaml and planned by
// the batch machinery (batch.h) into DIR/runs/, so an atlas resumes like a batch. The results
// become an n x n matrix (rows: start edge, columns: goal edge; the diagonal needs no plan):
//
//   DIR/atlas.json  {"format": "regrasp.atlas/1", "scene", "scene_file", "edges",
//                    "engine_version", "cells": [CELL, ...]}   (n * n cells, row-major)
//   CELL            {"start_edge", "goal_edge", "scene", "status", "message", "cf_transitions",
//                    "nodes_start_tree", "nodes_goal_tree", "steps", "wall_time_s"}
//   DIR/atlas.csv   the cells, one line each, the CELL keys as columns
//
// `status` is a batch status (found, exhausted, budget, invalid, crashed, timeout) or "same" on
// the diagonal, where `scene` and `message` are empty and every number is null. A cell whose
// grasp cannot be built (a finger that cannot reach the object resting on that edge) is an
// `invalid` cell with the scene reader's message. `regrasp-plot atlas DIR` draws atlas.json.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "regrasp/app/batch.h"
#include "regrasp/planner/scene.h"

namespace regrasp::app {

/// "<scene_name>-e<start_edge>-to-e<goal_edge>": a cell's scene name.
std::string AtlasCellName(std::string_view scene_name, int start_edge, int goal_edge);

/// The n (n - 1) cell scenes of `scene` (n = its object's vertex count) in row-major order of
/// (start edge, goal edge), skipping the diagonal: `scene` with name AtlasCellName,
/// start.palm_edge = i and goal.palm_edge = j (the palm x of each grasp, the hand and the
/// planner settings unchanged) and a description naming the pair.
/// Throws InputError when a cell name would be longer than a scene name may be (100 characters).
std::vector<planner::Scene> AtlasScenes(const planner::Scene& scene);

/// Writes AtlasScenes(scene) as scene files (formats::SceneYaml) into `scenes_dir` (created if
/// missing), <cell name>.yaml each, and returns their paths in cell order. A file that already
/// holds the same text is left untouched (so a rerun keeps its hash and its plan); a different
/// one is replaced atomically. Throws InputError naming the file when it cannot be written.
std::vector<std::filesystem::path> WriteAtlasScenes(const planner::Scene& scene,
                                                    const std::filesystem::path& scenes_dir);

/// One matrix cell: the pair, and the outcome its batch row records (empty on the diagonal).
struct AtlasCell : BatchOutcome {
  int start_edge = 0;
  int goal_edge = 0;
  /// The cell scene's name; empty on the diagonal.
  std::string scene;
  /// The cell's batch status; nullopt on the diagonal (written "same").
  std::optional<BatchStatus> status;
};

struct Atlas {
  std::string scene;
  std::string scene_file;
  int edges = 0;
  std::string engine_version;
  /// edges * edges cells, row-major: cells[i * edges + j] is start edge i, goal edge j.
  std::vector<AtlasCell> cells;
};

/// The atlas of `scene` from the batch rows of its cell scenes (the rows RunBatch returns for
/// the files of WriteAtlasScenes: row k is the k-th off-diagonal cell in row-major order).
/// Throws InternalError when a row is missing or names another scene.
Atlas MakeAtlas(const planner::Scene& scene, std::string scene_file,
                const std::vector<BatchRow>& rows, std::string engine_version);

/// DIR/atlas.json's text (layout above), pretty-printed with 2 spaces, ending in a newline.
std::string AtlasJson(const Atlas& atlas);

/// DIR/atlas.csv's text: header start_edge,goal_edge,scene,status,message,cf_transitions,
/// nodes_start_tree,nodes_goal_tree,steps,wall_time_s, then one line per cell, RFC 4180 quoting.
std::string AtlasCsv(const Atlas& atlas);

/// The matrix as text, rows = start edge, columns = goal edge: a found cell shows its number
/// of CF transitions, the others a letter (x exhausted, b budget, ! invalid, c crashed,
/// t timeout, . same edge), then a legend and the count per status.
std::string AtlasText(const Atlas& atlas);

/// Writes out_dir/atlas.json and out_dir/atlas.csv, each atomically. Throws InputError.
void WriteAtlasFiles(const Atlas& atlas, const std::filesystem::path& out_dir);

}  // namespace regrasp::app
