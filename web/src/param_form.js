// The form of a selected stage, generated from its parameter declarations (type, unit, range,
// choices, default, help); problems from the server's validation are shown at their field.

// What a field's text means as a value of `spec`'s type; undefined: not given (the default).
// Text that does not read as the type is sent as it is, for validation to name the problem.
export function valueOf(spec, text) {
  if (spec.type === 'bool') return text;
  if (text === '') return undefined;
  if (spec.type === 'integer' || spec.type === 'number') {
    const n = Number(text);
    return text.trim() !== '' && Number.isFinite(n) ? n : text;
  }
  if (spec.type === 'vector3' || spec.type === 'matrix4' || spec.type === 'points3') {
    try {
      return JSON.parse(text);
    } catch {
      return text;
    }
  }
  return text;
}

function textOf(value) {
  if (value === undefined || value === null) return '';
  return typeof value === 'string' ? value : JSON.stringify(value);
}

function help(spec) {
  const parts = [spec.type + (spec.unit ? ` [${spec.unit}]` : '')];
  if (spec.expects) parts.push(spec.expects);
  parts.push(spec.required ? 'required' : `default ${textOf(spec.default) || '""'}`);
  return `${parts.join(' · ')} — ${spec.description}`;
}

// Fills `form` for `node` ({tag, type, inputs, params}) of stage `def`. handlers: change(param,
// value) on every edit (value undefined: back to the default), rename(tag), disconnect(input),
// remove().
export function renderForm(form, node, def, handlers) {
  form.replaceChildren();
  form.hidden = false;
  form.dataset.tag = node.tag;
  const title = document.createElement('h3');
  title.textContent = def.name;
  const description = document.createElement('div');
  description.className = 'help';
  description.textContent = def.description;
  const remove = document.createElement('button');
  remove.id = 'remove-stage';
  remove.textContent = 'Remove stage';
  remove.addEventListener('click', () => handlers.remove());
  form.append(title, description, remove);
  const tagField = document.createElement('label');
  tagField.className = 'field';
  tagField.textContent = 'tag ';
  const tagInput = document.createElement('input');
  tagInput.id = 'stage-tag';
  tagInput.value = node.tag;
  tagInput.addEventListener('change', () => handlers.rename(tagInput.value.trim()));
  tagField.append(tagInput);
  form.append(tagField);
  for (const input of node.inputs) {
    const row = document.createElement('div');
    row.className = 'input-row';
    row.dataset.input = input;
    row.textContent = `← ${input} `;
    const cut = document.createElement('button');
    cut.textContent = '×';
    cut.title = `disconnect ${input}`;
    cut.addEventListener('click', () => handlers.disconnect(input));
    row.append(cut);
    form.append(row);
  }
  for (const spec of def.params) {
    const field = document.createElement('div');
    field.className = 'field';
    field.dataset.param = spec.name;
    const label = document.createElement('label');
    label.textContent = spec.name;
    let input;
    const given = node.params[spec.name];
    if (spec.type === 'choice') {
      input = document.createElement('select');
      for (const c of spec.choices) {
        const option = document.createElement('option');
        option.value = option.textContent = c;
        input.append(option);
      }
      input.value = textOf(given ?? spec.default);
      input.addEventListener('change', () => handlers.change(spec.name, input.value));
    } else if (spec.type === 'bool') {
      input = document.createElement('input');
      input.type = 'checkbox';
      input.checked = Boolean(given ?? spec.default);
      input.addEventListener('change', () => handlers.change(spec.name, input.checked));
    } else {
      input = document.createElement('input');
      input.value = textOf(given);
      input.placeholder = textOf(spec.default);
      input.addEventListener('change', () =>
        handlers.change(spec.name, valueOf(spec, input.value)),
      );
    }
    input.name = spec.name;
    const hint = document.createElement('div');
    hint.className = 'help';
    hint.textContent = help(spec);
    const error = document.createElement('div');
    error.className = 'field-error';
    field.append(label, input, hint, error);
    form.append(field);
  }
}

// Shows `problems` ([{param, message}]) of the form's stage at their fields.
export function showFieldProblems(form, problems) {
  for (const field of form.querySelectorAll('.field[data-param]')) {
    const mine = problems.filter((p) => p.param === field.dataset.param);
    field.classList.toggle('invalid', mine.length > 0);
    field.querySelector('.field-error').textContent = mine.map((p) => p.message).join('; ');
  }
}
