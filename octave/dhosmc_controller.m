classdef dhosmc_controller < handle
  % c = dhosmc_controller (kind, params): a controller of KIND ('hosmc', 'delayed-hosmc',
  % 'linear', 'smc', 'super-twisting', 'twisting', 'quasi-continuous') to be sampled one
  % measurement at a time, e.g. inside a user's own loop or an S-function-like wrapper.
  % PARAMS is the struct of dhosmc_control (the keys of a [[controller]] table, params.observer,
  % params.design a struct of dhosmc_design_* or a design file) with params.step, the sampling
  % step (required by the ILF laws' windows and discretizations), and params.n, the plant order
  % (needed only where the other parameters do not imply it: quasi-continuous).
  %
  %   u = c.step (t, y)            one sample: y the n measured values at time t
  %   [u, V, psi] = c.step (t, y)  with V = V_y(y) and psi = Psi(y_t) (NaN where not defined)
  %   [u, V, psi, status] = c.step (t, y)  status: the sample rules' bits (0 normal; 1 a time not
  %                        after the last, u held; 2 a non-finite y, u held or 0 by on_nonfinite;
  %                        4 early; 8 a gap, V held; 16 saturated)
  %   c.reset ()                   back to the state before the first sample
  %
  % The same sequence of step calls gives the outputs of dhosmc_control bit for bit. The
  % properties are the values the controller was built from, read-only ([] where KIND has no
  % such parameter). The controller is held by the MEX file and freed when the last copy of c
  % is cleared. Errors: dhosmc:InputError, with the messages of the scenario reader.

  properties (SetAccess = private)
    kind = '';           % the controller kind
    order = 0;           % the plant order n (the length of y)
    sampling_step = 0;   % params.step
    observer = false;    % true when params.observer makes it output feedback
    K = [];              % the gain row (hosmc, delayed-hosmc, linear)
    P = [];              % the ILF matrix (hosmc, delayed-hosmc)
    v_min = [];          % clamp of V (hosmc)
    v_max = [];
    u_max = [];          % saturation of u (hosmc, delayed-hosmc)
    chi = [];            % chi of eq. (Psi) (delayed-hosmc)
    eta = [];            % the window of eq. (Psi) in seconds (delayed-hosmc)
    psi_min = [];        % floor on Psi (delayed-hosmc)
    on_nonfinite = [];   % u for a non-finite y: 'hold' or 'zero' (hosmc, delayed-hosmc)
    window_length = [];  % samples held by the window of eq. (Psi) (delayed-hosmc)
  end

  properties (Access = private)
    id = 0;  % the MEX file's handle
  end

  methods
    function obj = dhosmc_controller (kind, params)
      if nargin < 2
        params = struct ();
      end
      obj.id = dhosmc_mex ('controller_new', kind, params);
      info = dhosmc_mex ('controller_info', obj.id);
      for f = fieldnames (info)'
        obj.(f{1}) = info.(f{1});
      end
    end

    function [u, V, psi, status] = step (obj, t, y)
      [u, V, psi, status] = dhosmc_mex ('controller_step', obj.id, t, y);
    end

    function reset (obj)
      dhosmc_mex ('controller_reset', obj.id);
    end

    function delete (obj)
      if obj.id > 0
        dhosmc_mex ('controller_delete', obj.id);
        obj.id = 0;
      end
    end
  end
end
