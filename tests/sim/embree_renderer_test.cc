// placeholder: tests arrive with the renderer work (issue 3)
