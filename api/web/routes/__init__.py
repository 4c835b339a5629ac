"""HTTP routes, thin: parse the request, call the store or the models, shape the answer."""
