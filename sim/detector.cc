// placeholder: filled in by the moving-people work (issue 4)
