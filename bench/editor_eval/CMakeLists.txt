# bench/editor_eval
