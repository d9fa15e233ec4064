# touch_ui: see the issue tracker; the component's library target is added with its first code.
