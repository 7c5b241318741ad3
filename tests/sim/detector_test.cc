// placeholder: tests arrive with the moving-people work (issue 4)
