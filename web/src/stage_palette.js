// The editor's palette: every registered stage grouped by module (the name before the dot),
// filtered by a search over names and descriptions; items are dragged onto the canvas.
export function buildPalette(list, search, stages) {
  const render = () => {
    const words = search.value.toLowerCase().split(/\s+/).filter(Boolean);
    const groups = new Map();
    for (const s of stages) {
      const text = `${s.name} ${s.description}`.toLowerCase();
      if (!words.every((w) => text.includes(w))) continue;
      const module = s.name.split('.')[0];
      if (!groups.has(module)) groups.set(module, []);
      groups.get(module).push(s);
    }
    list.replaceChildren();
    for (const [module, members] of [...groups].sort((a, b) => a[0].localeCompare(b[0]))) {
      const group = document.createElement('div');
      group.className = 'palette-group';
      group.dataset.module = module;
      const heading = document.createElement('h3');
      heading.textContent = module;
      group.append(heading);
      for (const s of members) {
        const item = document.createElement('div');
        item.className = 'palette-item';
        item.draggable = true;
        item.dataset.type = s.name;
        item.title = s.description;
        const name = document.createElement('span');
        name.textContent = s.name.slice(module.length + 1);
        const description = document.createElement('span');
        description.className = 'description';
        description.textContent = s.description;
        item.append(name, description);
        item.addEventListener('dragstart', (e) => {
          e.dataTransfer.setData('application/x-cloudforge-stage', s.name);
          e.dataTransfer.effectAllowed = 'copy';
        });
        group.append(item);
      }
      list.append(group);
    }
  };
  search.addEventListener('input', render);
  render();
}
