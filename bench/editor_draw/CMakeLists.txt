# bench/editor_draw
