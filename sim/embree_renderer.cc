// placeholder: filled in by the renderer work (issue 3)
