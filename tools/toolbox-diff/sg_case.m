% sg_case.m -- run the original SynGrasp 2.2 on one scene (scene-format.md, version 1) and
% return what each toolbox call gave, under the keys and in the conventions of the
% reference cases (tests/reference/README.md): the same build (constructor, SGmoveHand,
% synergies, contacts, SGmakeObject, stiffness), the same calls, errors as {"error": msg},
% warnings per key (captured with evalc), NaN/Inf as null (jsonencode), complex values as
% {"re", "im"}.
%
% Supported scenes: the six built-in hands (pose for all but human24, applied to the
% finger bases as the reference cases did) and custom DH hands, q, synergies "identity" | "santello" | a
% matrix, fingertip and link contacts of the three types, object center and normals,
% scalar or matrix stiffness, dzr.
function e = sg_case(s)
  e = struct();
  e.toolbox = 'SynGrasp 2.2 (git ede1117) under GNU Octave';
  e.octave_version = OCTAVE_VERSION;
  warns = struct();
  errs = {};
  ctors = struct('paradigmatic', 'SGparadigmatic', 'three_fingered', 'SG3Fingered', ...
                 'human24', 'SGhuman24DoF', 'dlr_hit2', 'SGDLRHandII', 'modular', 'SGmodularHand', ...
                 'underactuated1', 'SGunderActuated1');
  if isfield(s.hand, 'fingers')
    % A custom hand: SGmakeFinger(dh, T * base, q0) per finger, then SGmakeHand.
    T = eye(4);
    if isfield(s, 'pose') && ~isempty(s.pose), T = s.pose; end
    fs = s.hand.fingers;
    if isstruct(fs), fs = num2cell(fs); end
    F = cell(1, numel(fs));
    for i = 1:numel(fs)
      F{i} = SGmakeFinger(fs{i}.dh, T * fs{i}.base, zeros(rows(fs{i}.dh), 1));
    end
    hand = SGmakeHand(F);
  else
    hand = builtin_hand(s, ctors);
  end
  q = s.q(:);
  hand = SGmoveHand(hand, q);
  syn = s.synergies;
  if ischar(syn) && strcmp(syn, 'santello')
    [qm, S] = SGsantelloSynergies;
    hand = SGdefineSynergies(hand, S, qm);
  elseif ~ischar(syn)
    hand = SGdefineSynergies(hand, syn, hand.q);
  end
  types = struct('hard_finger', 1, 'soft_finger', 2, 'complete', 3);
  cs = s.contacts;
  if isstruct(cs), cs = num2cell(cs); end
  for i = 1:numel(cs)
    c = cs{i};
    t = types.(c.type);
    if isfield(c, 'tip') && c.tip
      hand = SGaddFtipContact(hand, t, c.finger + 1);
    else
      hand = SGaddContact(hand, t, c.finger + 1, c.link + 1, c.alpha);
    end
  end
  ob = s.object;
  if isfield(ob, 'center') && ~isempty(ob.center)
    if isfield(ob, 'normals') && ~isempty(ob.normals)
      [hand, object] = SGmakeObject(hand, ob.center(:), ob.normals');
    else
      [hand, object] = SGmakeObject(hand, ob.center(:));
    end
  else
    [hand, object] = SGmakeObject(hand);
  end
  st = s.stiffness;
  hand = SGjointStiffness(hand, st.joint);
  hand = SGsynergyStiffness(hand, st.synergy);
  object = SGcontactStiffness(object, st.contact);

  e.nq = numel(hand.q); e.nz = size(hand.S, 2); e.nc = size(hand.cp, 2); e.nl = size(hand.H, 1);
  e.q_used = hand.q(:)';
  e.object_center = object.center(:)';
  e.fingertips = hand.ftips';
  e.H = hand.H; e.G = object.G; e.J = hand.J; e.S = hand.S;
  e.Kc = object.Kc; e.Kq = hand.Kq; e.Kz = hand.Kz;
  contacts = {};
  for i = 1:size(hand.cp, 2)
    contacts{end+1} = struct('point', hand.cp(1:3, i)', 'normal', object.normals(:, i)'); %#ok<AGROW>
  end
  e.contacts = contacts;

  [v, w, err] = call(@() SGquasistaticMaps(hand, object));
  put('maps', v, w, err);
  if isempty(err), e.maps = rmfield_if(e.maps, {'Uq', 'Z'}); end
  h2 = hand; h2.G = object.G;
  [v, w, err] = call(@() grasp_analysis(h2));
  put('internal_forces', v, w, err);
  [v, w, err] = call(@() rb_motions(hand, object));
  put('rigid_body_motions', v, w, err);
  [v, w, err] = call(@() SGgraspStiffness(hand, object));
  put('grasp_stiffness', v, w, err);
  [v, w, err] = call(@() quality(object.G, hand.J));
  put('quality', v, w, err);
  e.quality_reference_eig = reference_eig(object.G, hand.J);
  if ~isequal(hand.S, eye(size(hand.S, 1))) || size(hand.S, 1) ~= size(hand.S, 2)
    JS = hand.J * hand.S;
    [v, w, err] = call(@() quality(object.G, JS));
    put('quality_JS', v, w, err);
    e.quality_JS_reference_eig = reference_eig(object.G, JS);
  end
  [Gamma, w, err] = call(@() SGquasistaticHsolution(hand, object));
  if isempty(err)
    nd = 6; nh_cols = size(Gamma.wh, 2); nrb = size(Gamma.wrb, 2);
    hs = struct('size', size(Gamma.all), 'n_co', size(Gamma.wco, 2), 'nh', nh_cols, 'nrb', nrb);
    for b = {'co', 'h', 'rb'}
      for u = {'w', 's', 'u', 'zr'}
        hs.([u{1} b{1}]) = Gamma.([u{1} b{1}]);
      end
    end
    put('quasistatic_hsolution', hs, w, err);
    [v, w2, err2] = call(@() kin_manip(Gamma));
    put('kinematic_manipulability', v, w2, err2);
    [v, w2, err2] = call(@() force_manip(Gamma));
    put('force_manipulability_in_col_co', v, w2, err2);
  else
    put('quasistatic_hsolution', [], w, err);
  end
  if isfield(s, 'dzr') && ~isempty(s.dzr)
    [v, w, err] = call(@() quasistatic(hand, object, s.dzr(:)));
    put('quasistatic', v, w, err);
  end
  e.warnings = warns;
  e.error_keys = errs;
  e.null_keys = {};
  e.complex_keys = {};
  for k = fieldnames(e)'
    if any(strcmp(k{1}, {'warnings', 'error_keys', 'null_keys', 'complex_keys'})), continue; end
    [e.(k{1}), hasnan, iscx] = clean(e.(k{1}));
    if hasnan, e.null_keys{end+1} = k{1}; end
    if iscx, e.complex_keys{end+1} = k{1}; end
  end

  % The five indices, each call's warnings under its own name (as the reference cases).
  function put_quality(key, G, J)
    calls = {'mev', @() SGmanipEllipsoidVolume(G, J); 'gii', @() SGgraspIsotropyIndex(G); ...
             'msvg', @() SGminSVG(G); 'dtsc', @() SGdistSingularConfiguration(G, J); ...
             'uot', @() SGunifTransf(G, J)};
    qv = struct(); qw = struct();
    for i = 1:rows(calls)
      [v, w, err] = call(calls{i, 2});
      if ~isempty(err)
        e.(key) = struct('error', err);
        errs{end+1} = key;
        return;
      end
      qv.(calls{i, 1}) = v;
      if ~isempty(w), qw.(calls{i, 1}) = w; end
    end
    e.(key) = qv;
    if ~isempty(fieldnames(qw)), warns.(key) = qw; end
  end

  function put(key, v, w, err)
    if ~isempty(err)
      e.(key) = struct('error', err);
      errs{end+1} = key;
    else
      e.(key) = v;
    end
    if ~isempty(w)
      warns.(key) = w;
    end
  end
end

function hand = builtin_hand(s, ctors)
  ctor = ctors.(s.hand.model);
  if isfield(s, 'pose') && ~isempty(s.pose) && ~strcmp(s.hand.model, 'human24')
    hand = feval(ctor, s.pose);
  else
    hand = feval(ctor);
    if isfield(s, 'pose') && ~isempty(s.pose)
      for i = 1:numel(hand.F), hand.F{i}.base = s.pose * hand.F{i}.base; end
    end
  end
end

function s = rmfield_if(s, names)
  for i = 1:numel(names)
    if isfield(s, names{i}), s = rmfield(s, names{i}); end
  end
end

% Runs f, capturing its printed warnings (as the reference cases: the text of each line
% that starts with "warning:") and its error message.
function [v, w, err] = call(f)
  v = []; w = {}; err = '';
  lastwarn('');
  try
    txt = evalc('v = f();');
  catch ex
    err = ex.message;
    txt = '';
  end
  lines = strsplit(txt, "\n");
  for i = 1:numel(lines)
    L = strtrim(lines{i});
    % The message alone ("warning: " and ", rcond = ..." dropped), each once, as the
    % reference cases record it; "called from" lines are Octave's traceback.
    if strncmp(L, 'warning:', 8)
      m = strtrim(L(9:end));
      m = regexprep(m, ', rcond = .*$', '');
      if ~strncmp(m, 'called from', 11) && ~any(strcmp(w, m)), w{end+1} = m; end %#ok<AGROW>
    end
  end
end

function E = grasp_analysis(h2)
  [E, V, N] = SGgraspAnalysis(h2); %#ok<ASGLU>
end

function rb = rb_motions(hand, object)
  rb = SGrbMotions(hand, object);
end

% The five formulas with eig instead of eigs (not SynGrasp output).
function r = reference_eig(G, J)
  r = struct();
  try
    GG = G * G';
    ev = sort(real(eig((GG + GG') / 2)));
    if rank(G) < rows(G), ev(1) = 0; end
    r.msvg = sqrt(max(ev(1), 0));
    r.gii = sqrt(max(ev(1), 0)) / sqrt(ev(end));
    Gc = G' / GG;
    HO = Gc' * J;
    sv = svd(HO);
    r.dtsc = sv(end);
    r.uot = sv(1) / sv(end);
    r.mev = sqrt(det(HO * HO'));
  catch
  end
end

function km = kin_manip(Gamma)
  km = SGkinManipulability(Gamma);
  if isfield(km, 'kinellips'), km = rmfield(km, 'kinellips'); end
end

function fm = force_manip(Gamma)
  fm = SGforceManipulability(Gamma, 1:6);
  if isfield(fm, 'forcellips'), fm = rmfield(fm, 'forcellips'); end
end

function r = quasistatic(hand, object, dzr)
  v = SGquasistatic(hand, object, dzr);
  r = struct('dzr', dzr');
  names = {'du', 'delta_u'; 'dq', 'delta_q'; 'dz', 'delta_z'; 'dlambda', 'delta_lambda'; ...
           'dtau', 'delta_tau'; 'dsigma', 'delta_sigma'; 'dqr', 'delta_qr'};
  for i = 1:rows(names)
    if isfield(v, names{i, 2}), r.(names{i, 1}) = v.(names{i, 2})(:)'; end
  end
end

% Complex numbers as {"re", "im"}; reports whether any NaN/Inf or complex value was met.
function [v, hasnan, iscx] = clean(v)
  hasnan = false; iscx = false;
  if isstruct(v) && numel(v) == 1
    for k = fieldnames(v)'
      [v.(k{1}), a, b] = clean(v.(k{1}));
      hasnan = hasnan || a; iscx = iscx || b;
    end
  elseif iscell(v)
    for i = 1:numel(v)
      [v{i}, a, b] = clean(v{i});
      hasnan = hasnan || a; iscx = iscx || b;
    end
  elseif isnumeric(v)
    if ~isreal(v)
      iscx = true;
      hasnan = any(~isfinite(v(:)));
      v = struct('re', real(v), 'im', imag(v));
    else
      hasnan = any(~isfinite(v(:)));
    end
  end
end
