"""The CFD in the coupled run: moving mesh, ALE dual time, remeshing, loads and fields."""
