# facegraph-editor: the node editor.  Layers point one way:
#   model/  the document, selection, commands with undo, layout and curve
#           edits, autosave (plain C, no SDL; tested headless)
#   eval/   evaluation on a worker thread with one fg_runtime (no SDL)
#   ui/     the immediate-mode widget layer over SDL_Renderer + SDL2_ttf
#   app/    the window: draws the model, maps input to commands
# Each folder is one static library; app/ adds the executable.
foreach(dir model eval ui app)
  add_subdirectory(${dir})
endforeach()
