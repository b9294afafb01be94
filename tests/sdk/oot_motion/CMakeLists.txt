# A plugin project written from docs/plugin-guide.md and the installed
# header only (tests/sdk/out_of_tree.sh builds it against a temporary
# installation): a node whose input ports depend on a param, a motion →
# motion node, a sink writing a file and a runner command.  The whole build
# description is these lines.
cmake_minimum_required(VERSION 3.20)
project(oot_motion C)
find_package(facegraph REQUIRED)
facegraph_add_plugin(oot_motion SOURCES oot_motion.c LIBRARIES m)
