function R = dhosmc_control (kind, params, T, Y)
  % R = dhosmc_control (kind, params, T, Y): a fresh controller of KIND ('hosmc',
  % 'delayed-hosmc', 'linear', 'smc', 'super-twisting', 'twisting', 'quasi-continuous') run over
  % the samples Y (m-by-n, one measured y per row) taken at the times T (m-vector).
  % PARAMS is a struct whose fields are the keys of a [[controller]] table of a scenario file
  % (examples/README.md, "Controller keys"; dhosmc_mex ('controller_parameters') lists them):
  % e.g. struct ('c', [1 1], 'k1', 3, 'k2', 5). params.observer is a struct of the observer keys
  % (struct ('kind', 'levant', 'order', 2)); params.design a struct of dhosmc_design_homogeneous
  % or dhosmc_design_lmi (checked as a design file is), or a design file; params.step the
  % sampling step (default T(2) - T(1)).
  % The plant order n is the number of columns of Y. R has the m-by-1 fields u, V and psi (NaN
  % where the controller does not define them). Errors: dhosmc:InputError, with the messages of
  % the scenario reader. dhosmc_controller is the same controller as an object, one sample at a
  % time.
  R = dhosmc_mex ('control', kind, params, T, Y);
end
